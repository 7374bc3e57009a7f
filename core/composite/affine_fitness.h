// The fitness f = c + sum_k w_k g_k of independent Gaussian posteriors g_k (one GP per output,
// paper section 4.6) is itself Gaussian: mean c + sum w_k mu_k, covariance sum w_k^2 Sigma_k.
// So composite affine objectives (log power density = log flux - log sigma_x - log sigma_y) get
// analytic acquisition: this class is a Model of the fitness.
#pragma once

#include <memory>
#include <vector>

#include "core/model/model.h"

namespace alignd::composite {

class AffineFitnessModel : public Model {
public:
    // Throws InvalidInput unless the models share a dimension and weights match their number.
    AffineFitnessModel(std::vector<std::shared_ptr<const Model>> outputs, std::vector<double> weights,
                       double offset = 0.0);
    int dim() const override;
    int num_observations() const override;
    Posterior posterior(const Eigen::MatrixXd& X, bool with_gradient = false) const override;
    MarginalPosterior marginal_posterior(const Eigen::MatrixXd& X, bool with_gradient = false) const override;
    // sum w_k^2 noise_k: the noise of the fitness computed from noisy outputs.
    double noise_variance() const override;

private:
    std::vector<std::shared_ptr<const Model>> outputs_;
    std::vector<double> weights_;
    double offset_;
};

}  // namespace alignd::composite
