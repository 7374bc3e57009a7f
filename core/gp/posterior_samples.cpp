#include "core/gp/posterior_samples.h"

#include <string>

#include "core/error.h"

namespace alignd::gp {

Eigen::MatrixXd posterior_cholesky(const Eigen::MatrixXd& covariance) {
    const Eigen::Index q = covariance.rows();
    if (!covariance.allFinite())
        throw NumericalError("posterior covariance (" + std::to_string(q) + " points) contains NaN or inf");
    Eigen::LLT<Eigen::MatrixXd> llt(covariance);
    if (llt.info() == Eigen::Success) return llt.matrixL();
    // Posterior covariances of nearby points are only semi-definite in floating point.
    const double scale = std::max(covariance.diagonal().mean(), 1e-300);
    for (double jitter = 1e-9; jitter <= 1e-3; jitter *= 10.0) {
        Eigen::MatrixXd A = covariance;
        A.diagonal().array() += jitter * scale;
        llt.compute(A);
        if (llt.info() == Eigen::Success) return llt.matrixL();
    }
    const double min_eig =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(covariance).eigenvalues().minCoeff();
    throw NumericalError("posterior covariance of " + std::to_string(q) +
                         " points is not positive semi-definite (smallest eigenvalue " +
                         std::to_string(min_eig) + ", mean variance " + std::to_string(scale) +
                         ") even with 1e-3 relative jitter");
}

Eigen::MatrixXd sample_posterior(const Posterior& posterior, const Eigen::MatrixXd& base_samples) {
    const Eigen::Index q = posterior.mean.size();
    if (base_samples.cols() != q)
        throw InvalidInput("sample_posterior: base samples have " + std::to_string(base_samples.cols()) +
                           " columns for " + std::to_string(q) + " points");
    const Eigen::MatrixXd L = posterior_cholesky(posterior.covariance);
    return (base_samples * L.transpose()).rowwise() + posterior.mean.transpose();
}

}  // namespace alignd::gp
