#include "core/acquisition/monte_carlo.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace alignd::acquisition {

MonteCarloAcquisition::MonteCarloAcquisition(std::shared_ptr<const FitnessSampler> sampler,
                                             AcquisitionContext context)
    : sampler_(std::move(sampler)), context_(std::move(context)) {
    if (!sampler_) throw InvalidInput("Monte-Carlo acquisition needs a sampler");
}

double MonteCarloAcquisition::value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient) const {
    if (X.cols() != dim() || X.rows() < 1 || X.rows() > max_batch())
        throw InvalidInput("Monte-Carlo acquisition takes 1.." + std::to_string(max_batch()) +
                           " points of dimension " + std::to_string(dim()) + ", got " +
                           std::to_string(X.rows()) + "x" + std::to_string(X.cols()));
    const bool grad = gradient != nullptr;
    const PathwiseSamples samples = sampler_->sample(X, grad);
    Eigen::MatrixXd dlw;
    const Eigen::VectorXd lw = context_.weights.empty()
                                   ? Eigen::VectorXd::Zero(X.rows())
                                   : context_.weights.log_weights(X, grad ? &dlw : nullptr);
    if (!grad) return reduce(samples.values, samples.mean, lw, nullptr, nullptr, nullptr);
    Eigen::MatrixXd G;
    Eigen::VectorXd gmean, glw;
    const double v = reduce(samples.values, samples.mean, lw, &G, &gmean, &glw);
    *gradient = samples.pullback(G, gmean);
    if (!context_.weights.empty()) *gradient += glw.asDiagonal() * dlw;
    return v;
}

Eigen::VectorXd MonteCarloAcquisition::values(const Eigen::MatrixXd& candidates, int q) const {
    return batch_values(candidates, q, 0);
}

Eigen::VectorXd MonteCarloAcquisition::screen_values(const Eigen::MatrixXd& candidates, int q) const {
    return batch_values(candidates, q, kScreenSamples);
}

Eigen::VectorXd MonteCarloAcquisition::batch_values(const Eigen::MatrixXd& candidates, int q,
                                                    int num_samples) const {
    if (q < 1 || q > max_batch() || candidates.rows() % q != 0 || candidates.cols() != dim())
        throw InvalidInput("Monte-Carlo acquisition values(): " + std::to_string(candidates.rows()) + "x" +
                           std::to_string(candidates.cols()) + " candidates do not form batches of q = " +
                           std::to_string(q) + " points of dimension " + std::to_string(dim()));
    const Eigen::Index n = candidates.rows() / q;
    // Chunks of about 64 points: the joint posterior of a chunk costs little more than that of one
    // batch (the cross-covariances dominate), while its unused off-diagonal blocks stay small.
    const Eigen::Index per_chunk = std::max<Eigen::Index>(1, 64 / q);
    Eigen::VectorXd out(n);
    for (Eigen::Index c = 0; c < n; c += per_chunk) {
        const Eigen::Index m = std::min(per_chunk, n - c);
        const Eigen::MatrixXd X = candidates.middleRows(c * q, m * q);
        const PathwiseSamples samples = sampler_->sample_batches(X, q, num_samples);
        const Eigen::VectorXd lw =
            context_.weights.empty() ? Eigen::VectorXd::Zero(X.rows()) : context_.weights.log_weights(X);
        for (Eigen::Index b = 0; b < m; ++b)
            out(c + b) = reduce(samples.values.middleCols(b * q, q), samples.mean.segment(b * q, q),
                                lw.segment(b * q, q), nullptr, nullptr, nullptr);
    }
    return out;
}

double MonteCarloMaxAcquisition::reduce(const Eigen::MatrixXd& Y, const Eigen::VectorXd& mean,
                                        const Eigen::VectorXd& lw, Eigen::MatrixXd* G, Eigen::VectorXd* gmean,
                                        Eigen::VectorXd* glw) const {
    const Eigen::Index S = Y.rows(), q = Y.cols();
    const Eigen::VectorXd w = lw.array().exp();
    const double b = non_negative() ? 0.0 : context().baseline;
    if (G) {
        G->setZero(S, q);
        gmean->setZero(q);
        glw->setZero(q);
    }
    double total = 0.0;
    for (Eigen::Index s = 0; s < S; ++s) {
        double best = -std::numeric_limits<double>::infinity();
        Eigen::Index arg = 0;
        double best_du = 0.0, best_dm = 0.0, best_u = 0.0;
        for (Eigen::Index i = 0; i < q; ++i) {
            double du = 0.0, dm = 0.0;
            const double u = utility(Y(s, i), mean(i), &du, &dm);
            const double v = b + (u - b) * w(i);
            if (v > best) {
                best = v;
                arg = i;
                best_du = du;
                best_dm = dm;
                best_u = u;
            }
        }
        total += best;
        if (G) {
            // The max selects one point per sample; its weighted utility carries the gradient.
            (*G)(s, arg) += best_du * w(arg) / static_cast<double>(S);
            (*gmean)(arg) += best_dm * w(arg) / static_cast<double>(S);
            (*glw)(arg) += (best_u - b) * w(arg) / static_cast<double>(S);
        }
    }
    return total / static_cast<double>(S);
}

}  // namespace alignd::acquisition
