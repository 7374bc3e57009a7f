// Shared machinery of the analytic acquisition functions A(mu(x), sigma(x)) of paper section 3.1:
// one point at a time (q = 1), gradients through d mu / dx and d sigma / dx = (d sigma^2 / dx) / 2 sigma.
#pragma once

#include <memory>

#include "core/acquisition/acquisition.h"

namespace alignd::acquisition {

class AnalyticAcquisition : public Acquisition {
public:
    // How validity and constraint weights p combine with the value A.
    enum class Weighting {
        log_additive,    // log A + log p (log-EI)
        multiplicative,  // A p (EI, PI: non-negative)
        above_baseline   // baseline + p (A - baseline) (UCB, EM: any sign)
    };

    AnalyticAcquisition(std::shared_ptr<const Model> model, AcquisitionContext context, Weighting weighting);
    int dim() const override { return model_->dim(); }
    int max_batch() const override { return 1; }
    bool log_space() const override { return weighting_ == Weighting::log_additive; }
    double value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient = nullptr) const override;
    Eigen::VectorXd values(const Eigen::MatrixXd& candidates, int q) const override;

    // A(mu, sigma) before weighting, with its partial derivatives when the pointers are not null.
    virtual double utility(double mu, double sigma, double* dmu, double* dsigma) const = 0;

protected:
    const AcquisitionContext& context() const { return context_; }

private:
    double weigh(double a, double log_w, double* da, double* dlog_w) const;

    std::shared_ptr<const Model> model_;
    AcquisitionContext context_;
    Weighting weighting_;
};

// Posterior standard deviation floor: a point on top of a noise-free observation has sigma = 0,
// where z = (mu - f*) / sigma is undefined; the floor keeps every analytic acquisition finite.
inline constexpr double kSigmaFloor = 1e-12;

}  // namespace alignd::acquisition
