#include "core/acquisition/expected_improvement.h"

#include "core/acquisition/normal.h"

namespace alignd::acquisition {

double ExpectedImprovement::utility(double mu, double sigma, double* dmu, double* dsigma) const {
    const double z = (mu - context().best_f) / sigma;
    // dEI/dmu = Phi(z), dEI/dsigma = phi(z) (since h'(z) = Phi(z)).
    if (dmu) *dmu = normal_cdf(z);
    if (dsigma) *dsigma = normal_pdf(z);
    return sigma * ei_h(z);
}

}  // namespace alignd::acquisition
