#include "core/linalg/solve.h"

#include <string>

#include "core/error.h"

namespace alignd::linalg {

Eigen::VectorXd solve_spd(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
    if (A.rows() != A.cols() || A.rows() != b.size())
        throw InvalidInput("solve_spd: shape mismatch, A is " + std::to_string(A.rows()) + "x" +
                           std::to_string(A.cols()) + ", b has " + std::to_string(b.size()) + " entries");
    Eigen::LLT<Eigen::MatrixXd> llt(A);
    if (llt.info() != Eigen::Success)
        throw NumericalError("solve_spd: the " + std::to_string(A.rows()) + "x" + std::to_string(A.rows()) +
                             " matrix is not positive definite");
    return llt.solve(b);
}

}  // namespace alignd::linalg
