// Latin hypercube sample: each dimension's n strata [k/n, (k+1)/n) hold exactly one point, jittered
// uniformly within its stratum; strata are permuted independently per dimension.
#pragma once

#include <Eigen/Dense>
#include <cstdint>

namespace alignd::sampling {

Eigen::MatrixXd latin_hypercube(int n, int dim, std::uint64_t seed = 0);

}  // namespace alignd::sampling
