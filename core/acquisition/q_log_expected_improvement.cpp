#include "core/acquisition/q_log_expected_improvement.h"

#include <cmath>

#include "core/acquisition/normal.h"

namespace alignd::acquisition {

QLogExpectedImprovement::QLogExpectedImprovement(std::shared_ptr<const FitnessSampler> sampler,
                                                 AcquisitionContext context, double tau_relu, double tau_max)
    : MonteCarloAcquisition(std::move(sampler), std::move(context)), tau_relu_(tau_relu), tau_max_(tau_max) {}

double QLogExpectedImprovement::reduce(const Eigen::MatrixXd& Y, const Eigen::VectorXd&,
                                       const Eigen::VectorXd& lw, Eigen::MatrixXd* G, Eigen::VectorXd* gmean,
                                       Eigen::VectorXd* glw) const {
    const Eigen::Index S = Y.rows(), q = Y.cols();
    const double tau0 = tau_relu_ * context().scale;
    Eigen::MatrixXd l(S, q), dl(S, q);
    for (Eigen::Index s = 0; s < S; ++s)
        for (Eigen::Index i = 0; i < q; ++i) {
            double d = 0.0;
            l(s, i) = log_fatplus(Y(s, i) - context().best_f, tau0, &d) + lw(i);
            dl(s, i) = d;
        }
    // Smooth max over the batch: m_s = tau_max logsumexp_i(l_si / tau_max); its softmax weights.
    Eigen::VectorXd m(S);
    Eigen::MatrixXd soft(S, q);
    for (Eigen::Index s = 0; s < S; ++s) {
        const double top = l.row(s).maxCoeff();
        const Eigen::ArrayXd e = ((l.row(s).array() - top) / tau_max_).exp();
        const double sum = e.sum();
        m(s) = top + tau_max_ * std::log(sum);
        soft.row(s) = (e / sum).matrix();
    }
    // log mean_s exp(m_s).
    const double mtop = m.maxCoeff();
    const Eigen::ArrayXd em = (m.array() - mtop).exp();
    const double esum = em.sum();
    const double value = mtop + std::log(esum) - std::log(static_cast<double>(S));
    if (G) {
        const Eigen::ArrayXd wm = em / esum;          // dA/dm_s
        *G = (soft.array().colwise() * wm).matrix();  // dA/dl_si
        *glw = G->colwise().sum().transpose();
        *G = G->cwiseProduct(dl);
        gmean->setZero(q);
    }
    return value;
}

}  // namespace alignd::acquisition
