// Hartmann-6, x in [0, 1]^6: f = sum_i alpha_i exp(-sum_j A_ij (x_j - P_ij)^2), the constants of
// Dixon and Szego (as in BoTorch's Hartmann), maximum 3.32237.
#include <cmath>

#include "bench/problems/scalar_problem.h"

namespace alignd::bench {

std::unique_ptr<BenchProblem> make_hartmann6() {
    std::vector<Dof> dofs;
    for (int j = 0; j < 6; ++j) dofs.push_back(ScalarProblem::dof("x" + std::to_string(j + 1), 0, 1));
    return std::make_unique<ScalarProblem>("hartmann6", dofs, 3.32237, [](const std::vector<double>& x) {
        static const double alpha[4] = {1.0, 1.2, 3.0, 3.2};
        static const double A[4][6] = {{10, 3, 17, 3.5, 1.7, 8},
                                       {0.05, 10, 17, 0.1, 8, 14},
                                       {3, 3.5, 1.7, 10, 17, 8},
                                       {17, 8, 0.05, 10, 0.1, 14}};
        static const double P[4][6] = {{0.1312, 0.1696, 0.5569, 0.0124, 0.8283, 0.5886},
                                       {0.2329, 0.4135, 0.8307, 0.3736, 0.1004, 0.9991},
                                       {0.2348, 0.1451, 0.3522, 0.2883, 0.3047, 0.6650},
                                       {0.4047, 0.8828, 0.8732, 0.5743, 0.1091, 0.0381}};
        double f = 0.0;
        for (int i = 0; i < 4; ++i) {
            double s = 0.0;
            for (int j = 0; j < 6; ++j) s += A[i][j] * (x[j] - P[i][j]) * (x[j] - P[i][j]);
            f += alpha[i] * std::exp(-s);
        }
        return f;
    });
}

}  // namespace alignd::bench
