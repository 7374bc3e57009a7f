// Himmelblau (2-D), x in [-5, 5]^2: f = -((x1^2 + x2 - 11)^2 + (x1 + x2^2 - 7)^2), maximum 0.
#include "bench/problems/scalar_problem.h"

namespace alignd::bench {

std::unique_ptr<BenchProblem> make_himmelblau() {
    return std::make_unique<ScalarProblem>(
        "himmelblau", std::vector<Dof>{ScalarProblem::dof("x1", -5, 5), ScalarProblem::dof("x2", -5, 5)}, 0.0,
        [](const std::vector<double>& x) {
            const double a = x[0] * x[0] + x[1] - 11.0, b = x[0] + x[1] * x[1] - 7.0;
            return -(a * a + b * b);
        });
}

}  // namespace alignd::bench
