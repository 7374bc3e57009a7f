#include "core/sampling/latin_hypercube.h"

#include <algorithm>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"

namespace alignd::sampling {

Eigen::MatrixXd latin_hypercube(int n, int dim, std::uint64_t seed) {
    if (n < 0 || dim < 1)
        throw InvalidInput("Latin hypercube: need n >= 0 and dim >= 1, got n = " + std::to_string(n) +
                           ", dim = " + std::to_string(dim));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::MatrixXd points(n, dim);
    std::vector<int> strata(static_cast<std::size_t>(n));
    for (int j = 0; j < dim; ++j) {
        std::iota(strata.begin(), strata.end(), 0);
        std::shuffle(strata.begin(), strata.end(), rng);
        for (int i = 0; i < n; ++i) points(i, j) = (strata[static_cast<std::size_t>(i)] + u(rng)) / n;
    }
    return points;
}

}  // namespace alignd::sampling
