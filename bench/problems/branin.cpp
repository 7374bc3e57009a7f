// Branin (2-D), x1 in [-5, 10], x2 in [0, 15]: f = -(a (x2 - b x1^2 + c x1 - r)^2 + s (1 - t) cos x1 + s),
// maximum -0.397887.
#include <cmath>
#include <numbers>

#include "bench/problems/scalar_problem.h"

namespace alignd::bench {

std::unique_ptr<BenchProblem> make_branin() {
    return std::make_unique<ScalarProblem>(
        "branin", std::vector<Dof>{ScalarProblem::dof("x1", -5, 10), ScalarProblem::dof("x2", 0, 15)},
        -0.397887, [](const std::vector<double>& x) {
            constexpr double pi = std::numbers::pi;
            const double a = 1.0, b = 5.1 / (4 * pi * pi), c = 5.0 / pi, r = 6.0, s = 10.0,
                         t = 1.0 / (8 * pi);
            const double u = x[1] - b * x[0] * x[0] + c * x[0] - r;
            return -(a * u * u + s * (1 - t) * std::cos(x[0]) + s);
        });
}

}  // namespace alignd::bench
