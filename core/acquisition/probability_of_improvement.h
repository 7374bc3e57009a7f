// PI(x) = Phi((mu - f*) / sigma) (Kushner 1964).
#pragma once

#include "core/acquisition/analytic.h"

namespace alignd::acquisition {

class ProbabilityOfImprovement : public AnalyticAcquisition {
public:
    ProbabilityOfImprovement(std::shared_ptr<const Model> model, AcquisitionContext context)
        : AnalyticAcquisition(std::move(model), std::move(context), Weighting::multiplicative) {}
    double utility(double mu, double sigma, double* dmu, double* dsigma) const override;
};

}  // namespace alignd::acquisition
