#include "core/acquisition/monte_carlo.h"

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
