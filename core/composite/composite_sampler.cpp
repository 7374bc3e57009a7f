#include "core/composite/composite_sampler.h"

#include <algorithm>

#include "core/error.h"

namespace alignd::composite {

CompositeSampler::CompositeSampler(std::vector<std::shared_ptr<const Model>> outputs,
                                   std::vector<Eigen::MatrixXd> base_samples, Fitness fitness,
                                   FitnessGradient gradient)
    : outputs_(std::move(outputs)), fitness_(std::move(fitness)), gradient_(std::move(gradient)) {
    if (outputs_.empty() || outputs_.size() != base_samples.size())
        throw InvalidInput("composite sampler needs one set of base samples per output model");
    if (!fitness_ || !gradient_) throw InvalidInput("composite sampler needs a fitness and its gradient");
    for (const auto& b : base_samples)
        if (b.rows() != base_samples.front().rows())
            throw InvalidInput("composite sampler: every output needs the same number of base samples");
    for (std::size_t k = 0; k < outputs_.size(); ++k)
        samplers_.emplace_back(outputs_[k], std::move(base_samples[k]));
}

int CompositeSampler::max_batch() const {
    int q = samplers_.front().max_batch();
    for (const auto& s : samplers_) q = std::min(q, s.max_batch());
    return q;
}

acquisition::PathwiseSamples CompositeSampler::sample(const Eigen::MatrixXd& X, bool with_gradient) const {
    const std::size_t K = samplers_.size();
    std::vector<acquisition::PathwiseSamples> per_output;
    per_output.reserve(K);
    for (const auto& s : samplers_) per_output.push_back(s.sample(X, with_gradient));
    const Eigen::Index S = per_output.front().values.rows(), q = X.rows();
    acquisition::PathwiseSamples out;
    out.values.resize(S, q);
    std::vector<Eigen::MatrixXd> dfdy(K, Eigen::MatrixXd(S, q));  // d fitness / d output k
    Eigen::VectorXd g(K);
    for (Eigen::Index s = 0; s < S; ++s)
        for (Eigen::Index i = 0; i < q; ++i) {
            for (std::size_t k = 0; k < K; ++k) g(static_cast<Eigen::Index>(k)) = per_output[k].values(s, i);
            out.values(s, i) = fitness_(g);
            if (with_gradient) {
                const Eigen::VectorXd grad = gradient_(g);
                for (std::size_t k = 0; k < K; ++k) dfdy[k](s, i) = grad(static_cast<Eigen::Index>(k));
            }
        }
    out.mean = out.values.colwise().mean().transpose();
    if (with_gradient) {
        auto parts = std::make_shared<std::vector<acquisition::PathwiseSamples>>(std::move(per_output));
        auto jac = std::make_shared<std::vector<Eigen::MatrixXd>>(std::move(dfdy));
        out.pullback = [parts, jac, S](const Eigen::MatrixXd& G, const Eigen::VectorXd& gmean) {
            // The mean is the sample average, so dA/dmean spreads evenly over the samples.
            const Eigen::MatrixXd Gt = G.rowwise() + (gmean / static_cast<double>(S)).transpose();
            Eigen::MatrixXd grad;
            for (std::size_t k = 0; k < parts->size(); ++k) {
                const Eigen::MatrixXd gk =
                    (*parts)[k].pullback(Gt.cwiseProduct((*jac)[k]), Eigen::VectorXd::Zero(Gt.cols()));
                grad = k == 0 ? gk : Eigen::MatrixXd(grad + gk);
            }
            return grad;
        };
    }
    return out;
}

acquisition::PathwiseSamples CompositeSampler::sample_batches(const Eigen::MatrixXd& X, int q,
                                                              int num_samples) const {
    std::vector<acquisition::PathwiseSamples> per_output;
    per_output.reserve(samplers_.size());
    for (const auto& s : samplers_) per_output.push_back(s.sample_batches(X, q, num_samples));
    const Eigen::Index S = per_output.front().values.rows(), n = X.rows();
    acquisition::PathwiseSamples out;
    out.values.resize(S, n);
    Eigen::VectorXd g(static_cast<Eigen::Index>(samplers_.size()));
    for (Eigen::Index s = 0; s < S; ++s)
        for (Eigen::Index i = 0; i < n; ++i) {
            for (std::size_t k = 0; k < samplers_.size(); ++k)
                g(static_cast<Eigen::Index>(k)) = per_output[k].values(s, i);
            out.values(s, i) = fitness_(g);
        }
    out.mean = out.values.colwise().mean().transpose();
    return out;
}

}  // namespace alignd::composite
