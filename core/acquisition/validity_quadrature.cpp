#include "core/acquisition/validity_quadrature.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace alignd::acquisition {

void gauss_hermite_normal(int n, Eigen::VectorXd& nodes, Eigen::VectorXd& weights) {
    if (n < 1) throw InvalidInput("Gauss-Hermite rule needs at least one node, got " + std::to_string(n));
    // He_{k+1}(z) = z He_k(z) - k He_{k-1}(z): the symmetric Jacobi matrix has zero diagonal and
    // off-diagonal sqrt(k); the weights are the squared first components of its eigenvectors.
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
    for (int k = 1; k < n; ++k) J(k, k - 1) = J(k - 1, k) = std::sqrt(static_cast<double>(k));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
    nodes = es.eigenvalues();
    weights = es.eigenvectors().row(0).transpose().array().square();
    weights /= weights.sum();
}

ValidityQuadrature::ValidityQuadrature(const classifier::DirichletClassifier& classifier, int valid_class,
                                       int nodes)
    : classifier_(classifier), valid_class_(valid_class) {
    if (classifier.num_classes() != 2)
        throw InvalidInput("validity quadrature needs a binary classifier, got " +
                           std::to_string(classifier.num_classes()) + " classes");
    if (valid_class != 0 && valid_class != 1)
        throw InvalidInput("validity quadrature: valid class must be 0 or 1");
    gauss_hermite_normal(nodes, nodes_, weights_);
}

Eigen::VectorXd ValidityQuadrature::probability_valid(const Eigen::MatrixXd& X,
                                                      Eigen::MatrixXd* gradient) const {
    const Eigen::Index q = X.rows();
    const bool with_gradient = gradient != nullptr;
    const MarginalPosterior pv = classifier_.class_model(valid_class_).marginal_posterior(X, with_gradient);
    const MarginalPosterior po =
        classifier_.class_model(1 - valid_class_).marginal_posterior(X, with_gradient);
    Eigen::VectorXd p(q);
    if (with_gradient) gradient->setZero(q, X.cols());
    for (Eigen::Index i = 0; i < q; ++i) {
        const double m = pv.mean(i) - po.mean(i);
        const double v = std::max(pv.variance(i), 0.0) + std::max(po.variance(i), 0.0);
        const double s = std::sqrt(v);
        // E[sigmoid(m + s Z)] and, for the gradient, E[sigmoid'] and E[sigmoid' Z].
        double e = 0.0, e1 = 0.0, ez = 0.0;
        for (Eigen::Index k = 0; k < nodes_.size(); ++k) {
            const double t = m + s * nodes_(k);
            const double sg = t >= 0 ? 1.0 / (1.0 + std::exp(-t)) : std::exp(t) / (1.0 + std::exp(t));
            e += weights_(k) * sg;
            const double d = sg * (1.0 - sg);
            e1 += weights_(k) * d;
            ez += weights_(k) * d * nodes_(k);
        }
        p(i) = e;
        if (with_gradient) {
            // dp = E[sigmoid'] dm + E[sigmoid' Z] ds, ds = dv / (2 s); ds is 0 where v vanished.
            gradient->row(i) = e1 * (pv.dmean.row(i) - po.dmean.row(i));
            if (s > 1e-150)
                gradient->row(i) += (ez / (2.0 * s)) * (pv.dvariance.row(i) + po.dvariance.row(i));
        }
    }
    return p;
}

}  // namespace alignd::acquisition
