#include "core/sampling/uniform.h"

#include <random>
#include <string>

#include "core/error.h"

namespace alignd::sampling {

Eigen::MatrixXd uniform(int n, int dim, std::uint64_t seed) {
    if (n < 0 || dim < 1)
        throw InvalidInput("uniform sample: need n >= 0 and dim >= 1, got n = " + std::to_string(n) +
                           ", dim = " + std::to_string(dim));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::MatrixXd points(n, dim);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < dim; ++j) points(i, j) = u(rng);
    return points;
}

}  // namespace alignd::sampling
