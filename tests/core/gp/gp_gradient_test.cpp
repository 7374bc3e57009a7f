#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include "core/gp/gp.h"
#include "core/sampling/sobol.h"
#include "tests/core/gp/gp_test_util.h"

using namespace alignd;
using kernel::Radial;
using kernel::TransformKind;

namespace {

gp::GaussianProcess make_model(Radial radial, TransformKind transform, int d, std::uint64_t seed) {
    gp::GPOptions opt;
    opt.kernel = {radial, transform, {}};
    gp::GaussianProcess model(d, opt);
    const int n = 10 + 2 * d;
    const Eigen::MatrixXd X = sampling::sobol(n, d, seed);
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i)
        y(i) = std::sin(5 * X(i, 0)) + X.row(i).squaredNorm() + 0.3 * std::cos(7 * X(i, d - 1));
    model.set_data(X, y);
    // Hyperparameters away from any symmetric point: distinct lengthscales, non-zero skew entries,
    // a noise well above the floor and a non-zero mean, so every component is exercised.
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd theta = model.hyperparameters();
    const auto& tr = model.kernel().transform();
    theta(0) = std::log(1.3);
    for (int i = 0; i < tr.num_lengthscales(); ++i) theta(1 + i) = std::log(0.4 + 0.25 * i + 0.1 * u(rng));
    for (int i = 0; i < tr.num_skew(); ++i) theta(1 + tr.num_lengthscales() + i) = 0.4 * u(rng);
    theta(theta.size() - 2) = std::log(0.03);
    theta(theta.size() - 1) = 0.2;
    model.set_hyperparameters(theta);
    return model;
}

}  // namespace

TEST_CASE(
    "Analytic marginal-likelihood gradients equal central finite differences for every kernel, transform and "
    "d") {
    for (Radial radial : {Radial::matern12, Radial::matern32, Radial::matern52, Radial::rbf})
        for (TransformKind transform : {TransformKind::latent, TransformKind::ard, TransformKind::isotropic})
            for (int d : {1, 2, 4, 8}) {
                const gp::GaussianProcess model =
                    make_model(radial, transform, d, static_cast<std::uint64_t>(d));
                const Eigen::VectorXd g = model.log_marginal_likelihood_gradient();
                const Eigen::VectorXd fd = test::lml_finite_differences(model);
                const double rel = (g - fd).norm() / fd.norm();
                INFO(kernel::to_string(radial)
                     << " " << kernel::to_string(transform) << " d = " << d << ": relative error " << rel
                     << "\nanalytic " << g.transpose() << "\nfinite   " << fd.transpose());
                CHECK(rel < 1e-5);
                // Component-wise too, relative to each component (floored at 1e-3 of the largest).
                const double floor = 1e-3 * fd.cwiseAbs().maxCoeff();
                for (Eigen::Index i = 0; i < g.size(); ++i)
                    CHECK(std::fabs(g(i) - fd(i)) <= 1e-5 * std::max(std::fabs(fd(i)), floor));
            }
}

TEST_CASE("Gradient of the penalized objective adds the log-prior gradient") {
    const gp::GaussianProcess model = make_model(Radial::matern52, TransformKind::latent, 3, 9);
    Eigen::VectorXd g;
    const double f = model.objective(&g);
    CHECK(f == Approx(model.log_marginal_likelihood() + model.log_prior()));
    gp::GaussianProcess copy = model;
    const Eigen::VectorXd theta = model.hyperparameters();
    for (Eigen::Index i = 0; i < theta.size(); ++i) {
        Eigen::VectorXd tp = theta, tm = theta;
        tp(i) += 1e-5;
        tm(i) -= 1e-5;
        copy.set_hyperparameters(tp);
        const double fp = copy.objective();
        copy.set_hyperparameters(tm);
        const double fm = copy.objective();
        CHECK(g(i) == Approx((fp - fm) / 2e-5).epsilon(1e-5).margin(1e-7));
    }
}

TEST_CASE("Posterior mean and covariance gradients in x equal central finite differences") {
    for (Radial radial : {Radial::matern32, Radial::matern52, Radial::rbf}) {
        const gp::GaussianProcess model = make_model(radial, TransformKind::latent, 3, 4);
        Eigen::MatrixXd Xq(3, 3);
        Xq << 0.21, 0.43, 0.65, 0.77, 0.12, 0.38, 0.5, 0.9, 0.05;
        const Posterior p = model.posterior(Xq, true);
        const MarginalPosterior m = model.marginal_posterior(Xq, true);
        const double h = 1e-6;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                Eigen::MatrixXd Xp = Xq, Xm = Xq;
                Xp(i, j) += h;
                Xm(i, j) -= h;
                const Posterior pp = model.posterior(Xp), pm = model.posterior(Xm);
                const double dmean_fd = (pp.mean(i) - pm.mean(i)) / (2 * h);
                CHECK(p.dmean(i, j) == Approx(dmean_fd).epsilon(1e-5).margin(1e-8));
                CHECK(m.dmean(i, j) == Approx(dmean_fd).epsilon(1e-5).margin(1e-8));
                const Eigen::MatrixXd dcov_fd = (pp.covariance - pm.covariance) / (2 * h);
                const Eigen::MatrixXd& dcov = p.dcovariance[static_cast<std::size_t>(i * 3 + j)];
                CHECK((dcov - dcov_fd).cwiseAbs().maxCoeff() <
                      1e-6 * std::max(1.0, dcov_fd.cwiseAbs().maxCoeff()));
                CHECK(m.dvariance(i, j) == Approx(dcov_fd(i, i)).epsilon(1e-5).margin(1e-8));
            }
        CHECK((m.mean - p.mean).cwiseAbs().maxCoeff() < 1e-12);
        CHECK((m.variance - p.variance()).cwiseAbs().maxCoeff() < 1e-12);
    }
}
