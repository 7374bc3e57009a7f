#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "core/acquisition/cost_aware.h"
#include "core/acquisition/expected_improvement.h"
#include "core/acquisition/expected_mean.h"
#include "core/acquisition/log_expected_improvement.h"
#include "core/acquisition/normal.h"
#include "core/acquisition/probability_of_improvement.h"
#include "core/acquisition/upper_confidence_bound.h"
#include "tests/core/acquisition/toy_model.h"

using namespace alignd;
using namespace alignd::acquisition;

namespace {
AcquisitionContext context(double best, bool weighted) {
    AcquisitionContext c;
    c.best_f = best;
    c.beta = 2.5;
    c.baseline = -2.0;
    if (weighted) c.weights = PointWeights({std::make_shared<test::ToyValidity>(3)});
    return c;
}

std::vector<std::unique_ptr<Acquisition>> all_analytic(std::shared_ptr<const Model> m, double best, bool w) {
    std::vector<std::unique_ptr<Acquisition>> a;
    a.push_back(std::make_unique<ExpectedImprovement>(m, context(best, w)));
    a.push_back(std::make_unique<LogExpectedImprovement>(m, context(best, w)));
    a.push_back(std::make_unique<ProbabilityOfImprovement>(m, context(best, w)));
    a.push_back(std::make_unique<UpperConfidenceBound>(m, context(best, w)));
    a.push_back(std::make_unique<ExpectedMean>(m, context(best, w)));
    return a;
}
}  // namespace

TEST_CASE("Analytic EI, PI, UCB and EM equal their closed forms and a large Monte-Carlo estimate") {
    auto model = std::make_shared<test::ToyModel>(3);
    Eigen::MatrixXd x(1, 3);
    x << 0.3, 0.7, 0.2;
    const Posterior p = model->posterior(x, false);
    const double mu = p.mean(0), sigma = std::sqrt(p.covariance(0, 0)), best = mu + 0.1;
    const Eigen::MatrixXd z = test::normal_samples(200000, 1, 7);
    const Eigen::ArrayXd y = mu + sigma * z.col(0).array();
    const double ei_mc = (y - best).max(0.0).mean();
    const double pi_mc = (y > best).cast<double>().mean();

    CHECK(ExpectedImprovement(model, context(best, false)).value(x) == Approx(ei_mc).epsilon(0.02));
    CHECK(ProbabilityOfImprovement(model, context(best, false)).value(x) == Approx(pi_mc).epsilon(0.02));
    const double zz = (mu - best) / sigma;
    CHECK(ExpectedImprovement(model, context(best, false)).value(x) ==
          Approx(sigma * (normal_pdf(zz) + zz * normal_cdf(zz))).epsilon(1e-12));
    CHECK(UpperConfidenceBound(model, context(best, false)).value(x) == Approx(mu + std::sqrt(2.5) * sigma));
    CHECK(ExpectedMean(model, context(best, false)).value(x) == Approx(mu));
}

TEST_CASE(
    "Analytic acquisition gradients equal central finite differences, with and without validity weights") {
    auto model = std::make_shared<test::ToyModel>(3);
    Eigen::MatrixXd x(1, 3);
    x << 0.31, 0.72, 0.18;
    const double best = model->posterior(x, false).mean(0) + 0.3;
    for (bool weighted : {false, true}) {
        for (const auto& a : all_analytic(model, best, weighted)) {
            Eigen::MatrixXd g;
            a->value(x, &g);
            const Eigen::MatrixXd fd =
                test::finite_difference([&](const Eigen::MatrixXd& y) { return a->value(y); }, x);
            INFO("weighted " << weighted);
            CHECK((g - fd).norm() <= 1e-6 * std::max(1.0, fd.norm()));
        }
    }
}

TEST_CASE("Log-EI equals log(EI) where EI is finite and keeps value and gradient where EI underflows") {
    auto model = std::make_shared<test::ToyModel>(3);
    Eigen::MatrixXd x(1, 3);
    x << 0.5, 0.4, 0.6;
    const double mu = model->posterior(x, false).mean(0);
    for (double gap : {-0.5, 0.0, 0.5, 2.0, 5.0}) {
        ExpectedImprovement ei(model, context(mu + gap, false));
        LogExpectedImprovement lei(model, context(mu + gap, false));
        CHECK(lei.value(x) == Approx(std::log(ei.value(x))).epsilon(1e-9));
    }
    // Incumbent 100 posterior standard deviations above: EI is exactly 0, log-EI is not.
    ExpectedImprovement ei(model, context(mu + 60.0, false));
    LogExpectedImprovement lei(model, context(mu + 60.0, false));
    Eigen::MatrixXd g_ei, g_lei;
    CHECK(ei.value(x, &g_ei) == 0.0);
    CHECK(g_ei.norm() == 0.0);
    const double v = lei.value(x, &g_lei);
    CHECK(std::isfinite(v));
    CHECK(g_lei.allFinite());
    CHECK(g_lei.norm() > 0.0);
    const Eigen::MatrixXd fd =
        test::finite_difference([&](const Eigen::MatrixXd& y) { return lei.value(y); }, x, 1e-7);
    CHECK((g_lei - fd).norm() <= 1e-4 * fd.norm());
}

TEST_CASE("Validity weighting multiplies EI and PI by p(valid) and adds log p to log-EI") {
    auto model = std::make_shared<test::ToyModel>(3);
    test::ToyValidity validity(3);
    Eigen::MatrixXd x(1, 3);
    x << 0.1, 0.9, 0.5;
    const double p = validity.probability_valid(x)(0);
    const double best = model->posterior(x, false).mean(0);
    CHECK(ExpectedImprovement(model, context(best, true)).value(x) ==
          Approx(p * ExpectedImprovement(model, context(best, false)).value(x)));
    CHECK(ProbabilityOfImprovement(model, context(best, true)).value(x) ==
          Approx(p * ProbabilityOfImprovement(model, context(best, false)).value(x)));
    CHECK(LogExpectedImprovement(model, context(best, true)).value(x) ==
          Approx(std::log(p) + LogExpectedImprovement(model, context(best, false)).value(x)));
    // UCB may be negative: it is weighted above the baseline so that an invalid point is never preferred.
    const double ucb = UpperConfidenceBound(model, context(best, false)).value(x);
    CHECK(UpperConfidenceBound(model, context(best, true)).value(x) == Approx(-2.0 + p * (ucb + 2.0)));
}

TEST_CASE("Batched candidate values equal point-by-point values") {
    auto model = std::make_shared<test::ToyModel>(3);
    const Eigen::MatrixXd X = (Eigen::MatrixXd::Random(150, 3).array() + 1.0) / 2.0;
    for (const auto& a : all_analytic(model, 0.8, true)) {
        const Eigen::VectorXd v = a->values(X, 1);
        for (int i = 0; i < 150; i += 7) CHECK(v(i) == Approx(a->value(X.row(i))).epsilon(1e-12));
    }
}

TEST_CASE("Cost-aware EI divides EI by the travel time from the current position, with its gradient") {
    auto model = std::make_shared<test::ToyModel>(3);
    Eigen::MatrixXd x(1, 3);
    x << 0.31, 0.72, 0.18;
    const double best = model->posterior(x, false).mean(0) + 0.2;
    auto ei = std::make_shared<ExpectedImprovement>(model, context(best, false));
    auto lei = std::make_shared<LogExpectedImprovement>(model, context(best, false));
    routing::MotionModel motion = routing::MotionModel::uniform(3, 1.0, 2.0, 0.3);
    motion.speed << 0.5, 1.0, 2.0;
    const Eigen::Vector3d here(0.5, 0.5, 0.5), scale(2.0, 1.0, 4.0);
    CostAwareAcquisition per_second(ei, motion, here, scale);
    CostAwareAcquisition log_per_second(lei, motion, here, scale);
    const double t = routing::move_time(motion, (here.array() * scale.array()).matrix(),
                                        (x.row(0).transpose().array() * scale.array()).matrix());
    CHECK(per_second.value(x) == Approx(ei->value(x) / (t + 0.1)));
    CHECK(log_per_second.value(x) == Approx(lei->value(x) - std::log(t + 0.1)));
    for (const CostAwareAcquisition* a : {&per_second, &log_per_second}) {
        Eigen::MatrixXd g;
        a->value(x, &g);
        const Eigen::MatrixXd fd =
            test::finite_difference([&](const Eigen::MatrixXd& y) { return a->value(y); }, x);
        CHECK((g - fd).norm() <= 1e-5 * std::max(1.0, fd.norm()));
    }
}
