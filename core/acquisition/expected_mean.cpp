#include "core/acquisition/expected_mean.h"

namespace alignd::acquisition {

double ExpectedMean::utility(double mu, double, double* dmu, double* dsigma) const {
    if (dmu) *dmu = 1.0;
    if (dsigma) *dsigma = 0.0;
    return mu;
}

}  // namespace alignd::acquisition
