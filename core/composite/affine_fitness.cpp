#include "core/composite/affine_fitness.h"

#include <algorithm>

#include "core/error.h"

namespace alignd::composite {

AffineFitnessModel::AffineFitnessModel(std::vector<std::shared_ptr<const Model>> outputs,
                                       std::vector<double> weights, double offset)
    : outputs_(std::move(outputs)), weights_(std::move(weights)), offset_(offset) {
    if (outputs_.empty()) throw InvalidInput("affine fitness needs at least one output model");
    if (outputs_.size() != weights_.size())
        throw InvalidInput("affine fitness: " + std::to_string(outputs_.size()) + " models but " +
                           std::to_string(weights_.size()) + " weights");
    for (const auto& m : outputs_)
        if (!m || m->dim() != outputs_.front()->dim())
            throw InvalidInput("affine fitness: output models must exist and share one input dimension");
}

int AffineFitnessModel::dim() const {
    return outputs_.front()->dim();
}

int AffineFitnessModel::num_observations() const {
    int n = 0;
    for (const auto& m : outputs_) n = std::max(n, m->num_observations());
    return n;
}

Posterior AffineFitnessModel::posterior(const Eigen::MatrixXd& X, bool with_gradient) const {
    Posterior out;
    const auto q = X.rows();
    const auto d = X.cols();
    out.mean = Eigen::VectorXd::Constant(q, offset_);
    out.covariance = Eigen::MatrixXd::Zero(q, q);
    if (with_gradient) {
        out.dmean = Eigen::MatrixXd::Zero(q, d);
        out.dcovariance.assign(static_cast<std::size_t>(q * d), Eigen::MatrixXd::Zero(q, q));
    }
    for (std::size_t k = 0; k < outputs_.size(); ++k) {
        const double w = weights_[k];
        if (w == 0.0) continue;
        const Posterior p = outputs_[k]->posterior(X, with_gradient);
        out.mean += w * p.mean;
        out.covariance += (w * w) * p.covariance;
        if (with_gradient) {
            out.dmean += w * p.dmean;
            for (std::size_t m = 0; m < out.dcovariance.size(); ++m)
                out.dcovariance[m] += (w * w) * p.dcovariance[m];
        }
    }
    return out;
}

MarginalPosterior AffineFitnessModel::marginal_posterior(const Eigen::MatrixXd& X, bool with_gradient) const {
    MarginalPosterior out;
    const auto q = X.rows();
    out.mean = Eigen::VectorXd::Constant(q, offset_);
    out.variance = Eigen::VectorXd::Zero(q);
    if (with_gradient) {
        out.dmean = Eigen::MatrixXd::Zero(q, X.cols());
        out.dvariance = Eigen::MatrixXd::Zero(q, X.cols());
    }
    for (std::size_t k = 0; k < outputs_.size(); ++k) {
        const double w = weights_[k];
        if (w == 0.0) continue;
        const MarginalPosterior p = outputs_[k]->marginal_posterior(X, with_gradient);
        out.mean += w * p.mean;
        out.variance += (w * w) * p.variance;
        if (with_gradient) {
            out.dmean += w * p.dmean;
            out.dvariance += (w * w) * p.dvariance;
        }
    }
    return out;
}

double AffineFitnessModel::noise_variance() const {
    double v = 0.0;
    for (std::size_t k = 0; k < outputs_.size(); ++k)
        v += weights_[k] * weights_[k] * outputs_[k]->noise_variance();
    return v;
}

}  // namespace alignd::composite
