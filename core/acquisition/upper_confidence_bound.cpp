#include "core/acquisition/upper_confidence_bound.h"

#include <cmath>

namespace alignd::acquisition {

double UpperConfidenceBound::utility(double mu, double sigma, double* dmu, double* dsigma) const {
    const double root_beta = std::sqrt(context().beta);
    if (dmu) *dmu = 1.0;
    if (dsigma) *dsigma = root_beta;
    return mu + root_beta * sigma;
}

}  // namespace alignd::acquisition
