#include "core/acquisition/q_probability_of_improvement.h"

#include <cmath>

namespace alignd::acquisition {

double QProbabilityOfImprovement::utility(double y, double, double* du_dy, double* du_dmu) const {
    const double tau = 1e-3 * context().scale;
    const double t = (y - context().best_f) / tau;
    const double s = t >= 0.0 ? 1.0 / (1.0 + std::exp(-t)) : std::exp(t) / (1.0 + std::exp(t));
    *du_dy = s * (1.0 - s) / tau;
    *du_dmu = 0.0;
    return s;
}

}  // namespace alignd::acquisition
