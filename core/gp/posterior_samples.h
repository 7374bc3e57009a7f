// Posterior samples by the reparameterization trick, f = mu + L z with L L^T = Sigma, from given
// base samples z (Monte-Carlo acquisition keeps z fixed so the acquisition is deterministic).
#pragma once

#include <Eigen/Dense>

#include "core/model/posterior.h"

namespace alignd::gp {

// Lower Cholesky factor of a posterior covariance, with a growing jitter ladder (1e-9, 1e-8, ...,
// 1e-3 times the mean variance) when it is only positive semi-definite. Throws NumericalError
// naming q and the smallest eigenvalue when no jitter rescues it.
Eigen::MatrixXd posterior_cholesky(const Eigen::MatrixXd& covariance);

// base_samples is S x q (e.g. normal_base_samples(S, q, seed)); returns S x q samples of f, row s
// = mean^T + (L z_s)^T.
Eigen::MatrixXd sample_posterior(const Posterior& posterior, const Eigen::MatrixXd& base_samples);

}  // namespace alignd::gp
