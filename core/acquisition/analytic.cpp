#include "core/acquisition/analytic.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace alignd::acquisition {

AnalyticAcquisition::AnalyticAcquisition(std::shared_ptr<const Model> model, AcquisitionContext context,
                                         Weighting weighting)
    : model_(std::move(model)), context_(std::move(context)), weighting_(weighting) {
    if (!model_) throw InvalidInput("analytic acquisition needs a model");
}

double AnalyticAcquisition::weigh(double a, double log_w, double* da, double* dlog_w) const {
    switch (weighting_) {
        case Weighting::log_additive:
            *da = 1.0;
            *dlog_w = 1.0;
            return a + log_w;
        case Weighting::multiplicative: {
            const double w = std::exp(log_w);
            *da = w;
            *dlog_w = a * w;
            return a * w;
        }
        case Weighting::above_baseline: {
            const double w = std::exp(log_w);
            const double b = context_.baseline;
            *da = w;
            *dlog_w = (a - b) * w;
            return b + (a - b) * w;
        }
    }
    return a;
}

double AnalyticAcquisition::value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient) const {
    if (X.rows() != 1 || X.cols() != dim())
        throw InvalidInput("analytic acquisition takes one point of dimension " + std::to_string(dim()) +
                           ", got " + std::to_string(X.rows()) + "x" + std::to_string(X.cols()));
    const bool grad = gradient != nullptr;
    const MarginalPosterior post = model_->marginal_posterior(X, grad);
    const double var = post.variance(0);
    const double sigma = std::sqrt(std::max(var, kSigmaFloor * kSigmaFloor));
    double du = 0.0, ds = 0.0;
    const double a = utility(post.mean(0), sigma, grad ? &du : nullptr, grad ? &ds : nullptr);
    Eigen::MatrixXd dlw;
    const double lw =
        context_.weights.empty() ? 0.0 : context_.weights.log_weights(X, grad ? &dlw : nullptr)(0);
    double da = 0.0, dl = 0.0;
    const double v = weigh(a, lw, &da, &dl);
    if (grad) {
        gradient->resize(1, dim());
        const bool sigma_floored = var <= kSigmaFloor * kSigmaFloor;
        for (int j = 0; j < dim(); ++j) {
            const double dsigma = sigma_floored ? 0.0 : post.dvariance(0, j) / (2.0 * sigma);
            (*gradient)(0, j) = da * (du * post.dmean(0, j) + ds * dsigma);
        }
        if (!context_.weights.empty()) *gradient += dl * dlw;
    }
    return v;
}

Eigen::VectorXd AnalyticAcquisition::values(const Eigen::MatrixXd& candidates, int q) const {
    if (q != 1) return Acquisition::values(candidates, q);
    // One batched marginal posterior for all candidates: no q x q covariance is formed.
    const Eigen::Index n = candidates.rows();
    Eigen::VectorXd out(n);
    const Eigen::VectorXd lw =
        context_.weights.empty() ? Eigen::VectorXd::Zero(n) : context_.weights.log_weights(candidates);
    const MarginalPosterior post = model_->marginal_posterior(candidates, false);
    for (Eigen::Index i = 0; i < n; ++i) {
        const double sigma = std::sqrt(std::max(post.variance(i), kSigmaFloor * kSigmaFloor));
        double da, dl;
        out(i) = weigh(utility(post.mean(i), sigma, nullptr, nullptr), lw(i), &da, &dl);
    }
    return out;
}

}  // namespace alignd::acquisition
