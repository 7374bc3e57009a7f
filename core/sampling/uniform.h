// Independent uniform points in [0,1)^dim from a seeded std::mt19937_64.
#pragma once

#include <Eigen/Dense>
#include <cstdint>

namespace alignd::sampling {

Eigen::MatrixXd uniform(int n, int dim, std::uint64_t seed = 0);

}  // namespace alignd::sampling
