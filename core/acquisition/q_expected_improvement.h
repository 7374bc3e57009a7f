// qEI = E[max_i (y_i - f*)_+] over the joint posterior of q points (Ginsbourger et al. 2010; Wilson et al.
// 2018). Exactly zero far from the incumbent, like EI: qLogEI is the default.
#pragma once

#include "core/acquisition/monte_carlo.h"

namespace alignd::acquisition {

class QExpectedImprovement : public MonteCarloMaxAcquisition {
public:
    using MonteCarloMaxAcquisition::MonteCarloMaxAcquisition;

protected:
    double utility(double y, double mu, double* du_dy, double* du_dmu) const override;
    bool non_negative() const override { return true; }
};

}  // namespace alignd::acquisition
