// Monte-Carlo batch acquisition (Wilson et al. 2018; BoTorch's MCAcquisitionFunction): the value
// of q points jointly is an average over fixed pathwise samples of a per-sample utility, so its
// gradient flows through the samples into the posterior mean and the Cholesky factor.
#pragma once

#include <memory>

#include "core/acquisition/acquisition.h"
#include "core/acquisition/sampler.h"

namespace alignd::acquisition {

class MonteCarloAcquisition : public Acquisition {
public:
    MonteCarloAcquisition(std::shared_ptr<const FitnessSampler> sampler, AcquisitionContext context);
    int dim() const override { return sampler_->dim(); }
    int max_batch() const override { return sampler_->max_batch(); }
    double value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient = nullptr) const override;
    // Scores chunks of batches through one sampler call and one weight call per chunk; equal to
    // value() per batch up to round-off.
    Eigen::VectorXd values(const Eigen::MatrixXd& candidates, int q) const override;
    // values() from the first kScreenSamples base samples (a prefix of a scrambled Sobol sequence
    // is itself balanced): a ranking of raw candidates at a quarter of the cost.
    Eigen::VectorXd screen_values(const Eigen::MatrixXd& candidates, int q) const override;
    static constexpr int kScreenSamples = 64;

protected:
    Eigen::VectorXd batch_values(const Eigen::MatrixXd& candidates, int q, int num_samples) const;
    // The Monte-Carlo estimate from samples Y (S x q), the posterior mean (q) and the log weights
    // of the points (q). When G is not null, fills G (S x q), gmean (q) and glw (q) with the
    // derivatives of the estimate in Y, mean and lw.
    virtual double reduce(const Eigen::MatrixXd& Y, const Eigen::VectorXd& mean, const Eigen::VectorXd& lw,
                          Eigen::MatrixXd* G, Eigen::VectorXd* gmean, Eigen::VectorXd* glw) const = 0;
    const AcquisitionContext& context() const { return context_; }

private:
    std::shared_ptr<const FitnessSampler> sampler_;
    AcquisitionContext context_;
};

// The q-batch functions whose per-sample value is the best point of the batch:
// A = mean_s max_i u_i(y_si), weighted per point (multiplicatively, or above the baseline).
class MonteCarloMaxAcquisition : public MonteCarloAcquisition {
public:
    using MonteCarloAcquisition::MonteCarloAcquisition;
    bool log_space() const override { return false; }

protected:
    // Per-sample utility u(y, mu) and its partial derivatives.
    virtual double utility(double y, double mu, double* du_dy, double* du_dmu) const = 0;
    // True when u >= 0 (weighted as p u); false weights as baseline + p (u - baseline).
    virtual bool non_negative() const = 0;
    double reduce(const Eigen::MatrixXd& Y, const Eigen::VectorXd& mean, const Eigen::VectorXd& lw,
                  Eigen::MatrixXd* G, Eigen::VectorXd* gmean, Eigen::VectorXd* glw) const override;
};

}  // namespace alignd::acquisition
