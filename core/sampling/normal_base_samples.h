// Quasi-random standard-normal base samples for Monte-Carlo acquisition: a scrambled Sobol sequence
// mapped through the inverse normal CDF (BoTorch's SobolQMCNormalSampler).
#pragma once

#include <Eigen/Dense>
#include <cstdint>

namespace alignd::sampling {

// Phi^-1(p) for p in (0,1), Wichura's AS241 (relative error ~1e-16). +-inf at 0 and 1.
double inverse_normal_cdf(double p);

// num_samples x dim matrix of N(0,1) base samples, seeded; dim <= SobolSequence::max_dim().
Eigen::MatrixXd normal_base_samples(int num_samples, int dim, std::uint64_t seed = 0);

// Squared centered L2 discrepancy of points in [0,1]^d (Hickernell 1998; scipy.stats.qmc.discrepancy
// method "CD"), smaller is more uniform.
double centered_l2_discrepancy(const Eigen::MatrixXd& points);

}  // namespace alignd::sampling
