#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "core/acquisition/expected_improvement.h"
#include "core/acquisition/q_expected_improvement.h"
#include "core/acquisition/q_log_expected_improvement.h"
#include "core/composite/affine_fitness.h"
#include "core/composite/composite_sampler.h"
#include "tests/core/acquisition/toy_model.h"

using namespace alignd;

namespace {
std::vector<std::shared_ptr<const Model>> three_outputs() {
    return {std::make_shared<test::ToyModel>(2, 0.5, 0.3, 0.1, 0.3),
            std::make_shared<test::ToyModel>(2, -0.2, 0.2, 0.05, 0.5),
            std::make_shared<test::ToyModel>(2, 0.1, 0.25, 0.08, 0.2)};
}
}  // namespace

TEST_CASE("The affine fitness of independent outputs has mean sum w mu and covariance sum w^2 Sigma") {
    const auto outs = three_outputs();
    const std::vector<double> w{1.0, -1.0, -1.0};
    composite::AffineFitnessModel f(outs, w, 0.25);
    Eigen::MatrixXd X(3, 2);
    X << 0.1, 0.2, 0.5, 0.5, 0.9, 0.3;
    const Posterior p = f.posterior(X, true);
    Eigen::VectorXd mean = Eigen::VectorXd::Constant(3, 0.25);
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(3, 3);
    for (int k = 0; k < 3; ++k) {
        const Posterior pk = outs[k]->posterior(X);
        mean += w[k] * pk.mean;
        cov += w[k] * w[k] * pk.covariance;
    }
    CHECK((p.mean - mean).norm() < 1e-12);
    CHECK((p.covariance - cov).norm() < 1e-12);
    const MarginalPosterior m = f.marginal_posterior(X, true);
    CHECK((m.variance - cov.diagonal()).norm() < 1e-12);
    // Gradients of the combined mean against finite differences.
    const Eigen::MatrixXd fd =
        test::finite_difference([&](const Eigen::MatrixXd& Y) { return f.posterior(Y).mean(1); }, X);
    CHECK((p.dmean.row(1) - fd.row(1)).norm() < 1e-7);
    CHECK(f.noise_variance() == Approx(3e-4));
}

TEST_CASE(
    "Monte-Carlo samples of an affine fitness through per-output samples agree with the analytic fitness "
    "model") {
    const auto outs = three_outputs();
    const std::vector<double> w{1.0, -1.0, -1.0};
    auto analytic = std::make_shared<composite::AffineFitnessModel>(outs, w);
    std::vector<Eigen::MatrixXd> base;
    for (unsigned k = 0; k < 3; ++k) base.push_back(test::normal_samples(60000, 1, 40 + k));
    auto sampler = std::make_shared<composite::CompositeSampler>(
        outs, base, [](const Eigen::VectorXd& g) { return g(0) - g(1) - g(2); },
        [](const Eigen::VectorXd&) { return Eigen::Vector3d(1, -1, -1).eval(); });
    Eigen::MatrixXd x(1, 2);
    x << 0.4, 0.6;
    acquisition::AcquisitionContext c;
    c.best_f = analytic->posterior(x).mean(0) + 0.1;
    CHECK(acquisition::QExpectedImprovement(sampler, c).value(x) ==
          Approx(acquisition::ExpectedImprovement(analytic, c).value(x)).epsilon(0.03));
}

TEST_CASE("A non-affine composite fitness has pathwise gradients equal to finite differences") {
    const auto outs = three_outputs();
    std::vector<Eigen::MatrixXd> base;
    for (unsigned k = 0; k < 3; ++k) base.push_back(test::normal_samples(64, 3, 50 + k));
    // Power density without logs: g0 / (1 + g1^2 + g2^2).
    auto fit = [](const Eigen::VectorXd& g) { return g(0) / (1.0 + g(1) * g(1) + g(2) * g(2)); };
    auto grad = [](const Eigen::VectorXd& g) {
        const double den = 1.0 + g(1) * g(1) + g(2) * g(2);
        return Eigen::Vector3d(1.0 / den, -2 * g(0) * g(1) / (den * den), -2 * g(0) * g(2) / (den * den))
            .eval();
    };
    auto sampler = std::make_shared<composite::CompositeSampler>(outs, base, fit, grad);
    Eigen::MatrixXd X(2, 2);
    X << 0.3, 0.7, 0.8, 0.2;
    acquisition::AcquisitionContext c;
    c.best_f = 0.3;
    acquisition::QLogExpectedImprovement qlei(sampler, c);
    Eigen::MatrixXd g;
    qlei.value(X, &g);
    const Eigen::MatrixXd fd =
        test::finite_difference([&](const Eigen::MatrixXd& Y) { return qlei.value(Y); }, X, 1e-7);
    CHECK((g - fd).norm() <= 1e-4 * std::max(1.0, fd.norm()));
}
