// qUCB = E[max_i mu_i + sqrt(beta pi / 2) |y_i - mu_i|] (Wilson et al. 2018, Eq. 4): equals UCB for q = 1.
#pragma once

#include "core/acquisition/monte_carlo.h"

namespace alignd::acquisition {

class QUpperConfidenceBound : public MonteCarloMaxAcquisition {
public:
    using MonteCarloMaxAcquisition::MonteCarloMaxAcquisition;

protected:
    double utility(double y, double mu, double* du_dy, double* du_dmu) const override;
    bool non_negative() const override { return false; }
};

}  // namespace alignd::acquisition
