// K^-1 from the Cholesky factor K = L L^T, in the structure LAPACK's dpotri uses: invert the
// triangle (dtrtri), then form L^-T L^-1 (dlauum), each recursively by halves so that the work is
// Eigen's blocked matrix products. Both steps exploit the triangular structure: n^3/3 flops each,
// against n^3 each for a triangular solve with the identity followed by a rank-n update (the
// gradient of the log marginal likelihood, Rasmussen and Williams Eq. 5.9, needs all of K^-1).
#pragma once

#include <Eigen/Dense>

namespace alignd::gp {

// L (n x n lower triangular; the strict upper part is ignored) -> K^-1 = L^-T L^-1 in Kinv (n x n,
// both triangles filled). `scratch` is resized to n x n and overwritten (kept by the caller to avoid
// allocations across calls).
void cholesky_inverse(const Eigen::MatrixXd& L, Eigen::MatrixXd& Kinv, Eigen::MatrixXd& scratch);

}  // namespace alignd::gp
