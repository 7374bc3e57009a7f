#include "core/acquisition/log_expected_improvement.h"

#include <cmath>

#include "core/acquisition/normal.h"

namespace alignd::acquisition {

double LogExpectedImprovement::utility(double mu, double sigma, double* dmu, double* dsigma) const {
    const double z = (mu - context().best_f) / sigma;
    // d/dmu = (dlog h/dz) / sigma; d/dsigma = 1/sigma - (dlog h/dz) z / sigma.
    const double g = (dmu || dsigma) ? dlog_ei_h(z) : 0.0;
    if (dmu) *dmu = g / sigma;
    if (dsigma) *dsigma = (1.0 - g * z) / sigma;
    return log_ei_h(z) + std::log(sigma);
}

}  // namespace alignd::acquisition
