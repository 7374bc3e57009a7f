// The joint posterior of one modelled output at a batch of q points: the contract between the GP
// engine (core/gp) and everything that consumes models (acquisition, composite objectives, agent).
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace alignd {

// Points are rows of X, in the normalized search domain [0,1]^d. Values are in the output's own
// units (de-standardized), for the latent function f (observation noise not included).
struct Posterior {
    Eigen::VectorXd mean;        // q: mu(x_i)
    Eigen::MatrixXd covariance;  // q x q: Sigma_ij = cov(f(x_i), f(x_j))

    // Present only when asked for (with_gradient = true).
    // dmean(i, j) = d mu(x_i) / d x_{i,j}   (q x d; mu(x_i) depends on x_i only)
    Eigen::MatrixXd dmean;
    // dcovariance[i * d + j] = d Sigma / d x_{i,j}   (q*d matrices, each q x q; only row and column i
    // are non-zero). Enough for pathwise gradients of Monte-Carlo acquisition through
    // the Cholesky factor of Sigma.
    std::vector<Eigen::MatrixXd> dcovariance;

    Eigen::VectorXd variance() const { return covariance.diagonal(); }
};

// Pointwise (marginal) posterior of q points: what candidate screening, analytic acquisition and
// the validity classifier need, without the q x q covariance (O(q n^2) instead of O(q^2 n)).
struct MarginalPosterior {
    Eigen::VectorXd mean;      // q: mu(x_i), output units
    Eigen::VectorXd variance;  // q: sigma^2(x_i) of f, output units squared
    // Present only when asked for: d mu(x_i) / d x_{i,j} and d sigma^2(x_i) / d x_{i,j} (q x d).
    Eigen::MatrixXd dmean;
    Eigen::MatrixXd dvariance;
};

}  // namespace alignd
