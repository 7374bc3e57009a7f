// UCB(x) = mu + sqrt(beta) sigma (Srinivas et al. 2010); beta from AcquisitionContext::beta.
#pragma once

#include "core/acquisition/analytic.h"

namespace alignd::acquisition {

class UpperConfidenceBound : public AnalyticAcquisition {
public:
    UpperConfidenceBound(std::shared_ptr<const Model> model, AcquisitionContext context)
        : AnalyticAcquisition(std::move(model), std::move(context), Weighting::above_baseline) {}
    double utility(double mu, double sigma, double* dmu, double* dsigma) const override;
};

}  // namespace alignd::acquisition
