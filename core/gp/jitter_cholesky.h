// The Cholesky factorization of a GP's covariance with a growing jitter ladder. A kernel matrix is
// positive semi-definite in exact arithmetic but can be numerically singular (duplicated or very
// close inputs, long lengthscales); each rung adds more diagonal jitter and factorizes afresh.
#pragma once

#include <Eigen/Dense>

namespace alignd::gp {

// Factorizes A = K + diag(diagonal) (K symmetric n x n, the lower triangle is read) plus jitter * I,
// jitter the first of 0, then 1e-9, 1e-8, ..., 1e-3 times the mean diagonal of A that succeeds. L
// receives the lower factor (strict upper part zero); returns the jitter used. If no rung works,
// throws NumericalError naming n, the input dimension `dim`, the jitter tried, and the eigenvalue
// range and condition number of A (or that A contains NaN or inf).
double jitter_cholesky(const Eigen::MatrixXd& K, const Eigen::VectorXd& diagonal, int dim,
                       Eigen::MatrixXd& L);

}  // namespace alignd::gp
