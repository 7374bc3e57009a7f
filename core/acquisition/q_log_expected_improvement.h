// qLogEI (Ament et al. 2023, Eq. 10): log of the Monte-Carlo expected improvement of a batch with
// both non-smooth steps relaxed and summed in log space,
//   qLogEI = log mean_s exp( tau_max log sum_i exp( (log fatplus_tau0(y_si - f*) + log w_i) / tau_max ) ),
// the smooth ReLU (fatplus, heavy-tailed) per point and the smooth max over the q points. Unlike
// qEI it is never exactly zero, so the optimizer has a gradient far from the incumbent.
// tau0 = 1e-6 x the fitness scale, tau_max = 1e-2 (BoTorch's defaults, in units of the scale).
#pragma once

#include "core/acquisition/monte_carlo.h"

namespace alignd::acquisition {

class QLogExpectedImprovement : public MonteCarloAcquisition {
public:
    QLogExpectedImprovement(std::shared_ptr<const FitnessSampler> sampler, AcquisitionContext context,
                            double tau_relu = 1e-6, double tau_max = 1e-2);
    bool log_space() const override { return true; }

protected:
    double reduce(const Eigen::MatrixXd& Y, const Eigen::VectorXd& mean, const Eigen::VectorXd& lw,
                  Eigen::MatrixXd* G, Eigen::VectorXd* gmean, Eigen::VectorXd* glw) const override;

private:
    double tau_relu_;
    double tau_max_;
};

}  // namespace alignd::acquisition
