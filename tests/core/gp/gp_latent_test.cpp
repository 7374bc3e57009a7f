#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "core/gp/gp.h"
#include "core/sampling/sobol.h"
#include "core/sampling/uniform.h"

using namespace alignd;

namespace {

// g(R x): a function of the coupled coordinate z1 = u . (x_a, x_b) - the situation of the paper's
// coupled-dimensions figure (a pitch and a translation that nearly cancel), plus mild effects of
// the other coordinates.
struct Problem {
    int d;
    Eigen::VectorXd u;  // the coupled direction (unit, in the first two axes)
    double operator()(const Eigen::RowVectorXd& x) const {
        const double z1 = u.dot((x.array() - 0.5).matrix().transpose());
        double y = std::sin(6.0 * z1) + 0.5 * z1 * z1;
        const double z2 = -u(1) * (x(0) - 0.5) + u(0) * (x(1) - 0.5);
        y += 0.15 * z2;
        for (int j = 2; j < d; ++j) y += 0.2 * std::cos(2.0 * x(j));
        return y;
    }
};

Eigen::VectorXd evaluate(const Problem& g, const Eigen::MatrixXd& X) {
    Eigen::VectorXd y(X.rows());
    for (Eigen::Index i = 0; i < X.rows(); ++i) y(i) = g(X.row(i));
    return y;
}

double angle_degrees(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return std::acos(std::min(1.0, std::fabs(a.normalized().dot(b.normalized())))) * 180.0 / std::numbers::pi;
}

void check_recovery(int d, double angle_deg) {
    const double phi = angle_deg * std::numbers::pi / 180.0;
    Problem g{d, Eigen::VectorXd::Zero(d)};
    g.u(0) = std::cos(phi);
    g.u(1) = std::sin(phi);
    const Eigen::MatrixXd X = sampling::sobol(32, d, 1);
    const Eigen::VectorXd y = evaluate(g, X);
    const Eigen::MatrixXd Xt = sampling::uniform(400, d, 2);
    const Eigen::VectorXd yt = evaluate(g, Xt);

    gp::FitOptions fit;
    fit.random_restarts = 4;
    fit.max_iterations = 300;
    gp::GPOptions latent_opt, ard_opt;
    ard_opt.kernel.transform = kernel::TransformKind::ard;
    gp::GaussianProcess latent(d, latent_opt), ard(d, ard_opt);
    latent.set_data(X, y);
    ard.set_data(X, y);
    const gp::FitReport rl = latent.fit(fit);
    const gp::FitReport ra = ard.fit(fit);

    // The direction of fastest variation under the learned metric T^T T is the coupled direction.
    const Eigen::MatrixXd T = latent.transform_matrix();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(T.transpose() * T);
    const Eigen::VectorXd v = eig.eigenvectors().col(d - 1);
    const double err = angle_degrees(v, g.u);
    const double rmse_latent = std::sqrt((latent.marginal_posterior(Xt).mean - yt).squaredNorm() / 400.0);
    const double rmse_ard = std::sqrt((ard.marginal_posterior(Xt).mean - yt).squaredNorm() / 400.0);
    WARN("d = " << d << ": direction error " << err << " deg; LML latent " << latent.log_marginal_likelihood()
                << " vs ARD " << ard.log_marginal_likelihood() << "; held-out RMSE latent " << rmse_latent
                << " vs ARD " << rmse_ard << "; fits " << rl.seconds << " s and " << ra.seconds << " s");
    CHECK(err < 5.0);
    CHECK(latent.log_marginal_likelihood() > ard.log_marginal_likelihood());
    CHECK(rmse_latent < rmse_ard);
}

}  // namespace

TEST_CASE("Latent kernel recovers a coupled direction within 5 degrees in 2-D and beats ARD") {
    check_recovery(2, 35.0);
}

TEST_CASE("Latent kernel recovers two coupled axes within 5 degrees in 4-D and beats ARD") {
    check_recovery(4, -50.0);
}
