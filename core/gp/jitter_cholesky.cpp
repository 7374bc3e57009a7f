#include "core/gp/jitter_cholesky.h"

#include <limits>
#include <sstream>

#include "core/error.h"

namespace alignd::gp {

double jitter_cholesky(const Eigen::MatrixXd& K, const Eigen::VectorXd& diagonal, int dim,
                       Eigen::MatrixXd& L) {
    const Eigen::Index n = K.rows();
    L = K;
    L.diagonal() += diagonal;
    if (n == 0) return 0.0;
    const double scale = L.diagonal().mean();
    // Each rung is a fresh factorization of A + jitter I; the caller keeps the jitter so that the
    // marginal likelihood and the posterior use the same matrix.
    for (double rel = 0.0; rel <= 1e-3 * 1.0001; rel = rel == 0.0 ? 1e-9 : rel * 10.0) {
        if (rel > 0.0) {
            L = K;
            L.diagonal().array() += diagonal.array() + rel * scale;
        }
        Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(L);
        if (llt.info() == Eigen::Success && L.diagonal().allFinite()) {
            L.triangularView<Eigen::StrictlyUpper>().setZero();
            return rel * scale;
        }
    }
    Eigen::MatrixXd A = K;
    A.diagonal() += diagonal;
    std::ostringstream msg;
    msg << "GP Cholesky failed for n = " << n << " observations in d = " << dim
        << " dimensions even with jitter " << 1e-3 * scale << " (1e-3 of the mean diagonal " << scale << ")";
    if (A.allFinite()) {
        const Eigen::VectorXd ev =
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues();
        msg << "; eigenvalues of K in [" << ev.minCoeff() << ", " << ev.maxCoeff() << "], condition number "
            << (ev.minCoeff() > 0 ? ev.maxCoeff() / ev.minCoeff() : std::numeric_limits<double>::infinity());
    } else {
        msg << "; K contains NaN or inf (hyperparameters or inputs out of range?)";
    }
    throw NumericalError(msg.str());
}

}  // namespace alignd::gp
