// EM(x) = mu(x) (paper Sec. 3.1): pure exploitation, used for the best point and for a final move.
#pragma once

#include "core/acquisition/analytic.h"

namespace alignd::acquisition {

class ExpectedMean : public AnalyticAcquisition {
public:
    ExpectedMean(std::shared_ptr<const Model> model, AcquisitionContext context)
        : AnalyticAcquisition(std::move(model), std::move(context), Weighting::above_baseline) {}
    double utility(double mu, double sigma, double* dmu, double* dsigma) const override;
};

}  // namespace alignd::acquisition
