// qEM = E[max_i y_i] (q simple regret): pure exploitation of the batch.
#pragma once

#include "core/acquisition/monte_carlo.h"

namespace alignd::acquisition {

class QExpectedMean : public MonteCarloMaxAcquisition {
public:
    using MonteCarloMaxAcquisition::MonteCarloMaxAcquisition;

protected:
    double utility(double y, double mu, double* du_dy, double* du_dmu) const override;
    bool non_negative() const override { return false; }
};

}  // namespace alignd::acquisition
