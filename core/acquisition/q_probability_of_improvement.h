// qPI = E[max_i sigmoid((y_i - f*) / tau)], tau = 1e-3 x the fitness scale (BoTorch's
// qProbabilityOfImprovement).
#pragma once

#include "core/acquisition/monte_carlo.h"

namespace alignd::acquisition {

class QProbabilityOfImprovement : public MonteCarloMaxAcquisition {
public:
    using MonteCarloMaxAcquisition::MonteCarloMaxAcquisition;

protected:
    double utility(double y, double mu, double* du_dy, double* du_dmu) const override;
    bool non_negative() const override { return true; }
};

}  // namespace alignd::acquisition
