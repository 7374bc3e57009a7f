#include "core/acquisition/outcome_constraint.h"

#include <cmath>

#include "core/acquisition/analytic.h"
#include "core/acquisition/normal.h"
#include "core/error.h"

namespace alignd::acquisition {

OutcomeConstraint::OutcomeConstraint(std::shared_ptr<const Model> model, double lower, double upper)
    : model_(std::move(model)), lower_(lower), upper_(upper) {
    if (!model_) throw InvalidInput("outcome constraint needs a model");
    if (!(lower < upper)) throw InvalidInput("outcome constraint needs lower < upper");
}

Eigen::VectorXd OutcomeConstraint::probability_valid(const Eigen::MatrixXd& X,
                                                     Eigen::MatrixXd* gradient) const {
    const Eigen::Index q = X.rows();
    const int d = dim();
    Eigen::VectorXd p(q);
    if (gradient) gradient->setZero(q, d);
    // Marginals only: the joint covariance is not needed and q can be a block of candidates.
    const MarginalPosterior post = model_->marginal_posterior(X, gradient != nullptr);
    for (Eigen::Index i = 0; i < q; ++i) {
        const double var = post.variance(i);
        const double sigma = std::sqrt(std::max(var, kSigmaFloor * kSigmaFloor));
        const double mu = post.mean(i);
        const double zu = std::isinf(upper_) ? 0.0 : (upper_ - mu) / sigma;
        const double zl = std::isinf(lower_) ? 0.0 : (lower_ - mu) / sigma;
        const double cu = std::isinf(upper_) ? 1.0 : normal_cdf(zu);
        const double cl = std::isinf(lower_) ? 0.0 : normal_cdf(zl);
        p(i) = std::max(cu - cl, 0.0);
        if (gradient) {
            const double pu = std::isinf(upper_) ? 0.0 : normal_pdf(zu);
            const double pl = std::isinf(lower_) ? 0.0 : normal_pdf(zl);
            for (int j = 0; j < d; ++j) {
                const double dsigma =
                    var <= kSigmaFloor * kSigmaFloor ? 0.0 : post.dvariance(i, j) / (2.0 * sigma);
                const double dmu = post.dmean(i, j);
                // dz = -(dmu + z dsigma) / sigma for z = (b - mu) / sigma.
                const double dzu = -(dmu + zu * dsigma) / sigma;
                const double dzl = -(dmu + zl * dsigma) / sigma;
                (*gradient)(i, j) = pu * dzu - pl * dzl;
            }
        }
    }
    return p;
}

}  // namespace alignd::acquisition
