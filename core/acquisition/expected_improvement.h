// EI(x) = sigma h(z), z = (mu - f*) / sigma, h(z) = phi(z) + z Phi(z) (paper Sec. 3.1). Underflows to exactly
// 0 when z << 0: prefer LogExpectedImprovement.
#pragma once

#include "core/acquisition/analytic.h"

namespace alignd::acquisition {

class ExpectedImprovement : public AnalyticAcquisition {
public:
    ExpectedImprovement(std::shared_ptr<const Model> model, AcquisitionContext context)
        : AnalyticAcquisition(std::move(model), std::move(context), Weighting::multiplicative) {}
    double utility(double mu, double sigma, double* dmu, double* dsigma) const override;
};

}  // namespace alignd::acquisition
