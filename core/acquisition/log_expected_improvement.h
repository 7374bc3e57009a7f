// log EI(x) = log h(z) + log sigma, evaluated without forming h (Ament et al. 2023, Eq. 9): finite, with a
// usable gradient, where EI underflows.
#pragma once

#include "core/acquisition/analytic.h"

namespace alignd::acquisition {

class LogExpectedImprovement : public AnalyticAcquisition {
public:
    LogExpectedImprovement(std::shared_ptr<const Model> model, AcquisitionContext context)
        : AnalyticAcquisition(std::move(model), std::move(context), Weighting::log_additive) {}
    double utility(double mu, double sigma, double* dmu, double* dsigma) const override;
};

}  // namespace alignd::acquisition
