#include "core/acquisition/probability_of_improvement.h"

#include "core/acquisition/normal.h"

namespace alignd::acquisition {

double ProbabilityOfImprovement::utility(double mu, double sigma, double* dmu, double* dsigma) const {
    const double z = (mu - context().best_f) / sigma;
    const double pdf = normal_pdf(z);
    if (dmu) *dmu = pdf / sigma;
    if (dsigma) *dsigma = -pdf * z / sigma;
    return normal_cdf(z);
}

}  // namespace alignd::acquisition
