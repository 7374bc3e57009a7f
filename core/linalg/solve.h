// Small dense solves shared by the GP engine and the image analysis.
#pragma once

#include <Eigen/Dense>

namespace alignd::linalg {

// Solves A x = b for symmetric positive-definite A by Cholesky (LLT). Throws NumericalError
// naming the matrix size when A is not positive definite.
Eigen::VectorXd solve_spd(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

}  // namespace alignd::linalg
