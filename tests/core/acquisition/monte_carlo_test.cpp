#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "core/acquisition/expected_improvement.h"
#include "core/acquisition/log_expected_improvement.h"
#include "core/acquisition/normal.h"
#include "core/acquisition/outcome_constraint.h"
#include "core/acquisition/probability_of_improvement.h"
#include "core/acquisition/q_expected_improvement.h"
#include "core/acquisition/q_expected_mean.h"
#include "core/acquisition/q_log_expected_improvement.h"
#include "core/acquisition/q_probability_of_improvement.h"
#include "core/acquisition/q_upper_confidence_bound.h"
#include "core/acquisition/upper_confidence_bound.h"
#include "tests/core/acquisition/toy_model.h"

using namespace alignd;
using namespace alignd::acquisition;

namespace {
AcquisitionContext context(double best, bool weighted, int d = 3) {
    AcquisitionContext c;
    c.best_f = best;
    c.beta = 2.5;
    c.scale = 1.0;
    c.baseline = -2.0;
    if (weighted) c.weights = PointWeights({std::make_shared<test::ToyValidity>(d)});
    return c;
}

std::vector<std::unique_ptr<Acquisition>> all_mc(std::shared_ptr<const FitnessSampler> s, double best,
                                                 bool w) {
    std::vector<std::unique_ptr<Acquisition>> a;
    a.push_back(std::make_unique<QExpectedImprovement>(s, context(best, w)));
    a.push_back(std::make_unique<QLogExpectedImprovement>(s, context(best, w)));
    a.push_back(std::make_unique<QProbabilityOfImprovement>(s, context(best, w)));
    a.push_back(std::make_unique<QUpperConfidenceBound>(s, context(best, w)));
    a.push_back(std::make_unique<QExpectedMean>(s, context(best, w)));
    return a;
}
}  // namespace

TEST_CASE("At q = 1 the Monte-Carlo functions converge to their analytic counterparts") {
    auto model = std::make_shared<test::ToyModel>(3);
    auto sampler = std::make_shared<GaussianSampler>(model, test::normal_samples(100000, 1, 3));
    Eigen::MatrixXd x(1, 3);
    x << 0.3, 0.7, 0.2;
    const double best = model->posterior(x, false).mean(0) + 0.1;
    const auto c = context(best, false);
    CHECK(QExpectedImprovement(sampler, c).value(x) ==
          Approx(ExpectedImprovement(model, c).value(x)).epsilon(0.02));
    CHECK(QProbabilityOfImprovement(sampler, c).value(x) ==
          Approx(ProbabilityOfImprovement(model, c).value(x)).epsilon(0.02));
    CHECK(QUpperConfidenceBound(sampler, c).value(x) ==
          Approx(UpperConfidenceBound(model, c).value(x)).epsilon(0.01));
    CHECK(QExpectedMean(sampler, c).value(x) == Approx(model->posterior(x, false).mean(0)).epsilon(0.01));
    CHECK(QLogExpectedImprovement(sampler, c).value(x) ==
          Approx(LogExpectedImprovement(model, c).value(x)).margin(0.03));
}

TEST_CASE("qEI of a batch equals a brute-force Monte-Carlo estimate from independent draws") {
    auto model = std::make_shared<test::ToyModel>(3);
    Eigen::MatrixXd X(3, 3);
    X << 0.3, 0.7, 0.2, 0.35, 0.6, 0.25, 0.9, 0.1, 0.5;
    const Posterior p = model->posterior(X, false);
    const double best = p.mean.maxCoeff() + 0.05;
    // Independent estimate: 400000 joint draws through Eigen's own Cholesky.
    const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(p.covariance).matrixL();
    const Eigen::MatrixXd Z = test::normal_samples(400000, 3, 99);
    const Eigen::MatrixXd Y = (Z * L.transpose()).rowwise() + p.mean.transpose();
    const double ref = (Y.array() - best).max(0.0).rowwise().maxCoeff().mean();
    auto sampler = std::make_shared<GaussianSampler>(model, test::normal_samples(50000, 4, 5));
    CHECK(QExpectedImprovement(sampler, context(best, false)).value(X) == Approx(ref).epsilon(0.02));
    // qLogEI relaxes the same quantity: its exponential is within the smoothing of qEI.
    CHECK(std::exp(QLogExpectedImprovement(sampler, context(best, false)).value(X)) ==
          Approx(ref).epsilon(0.05));
    // A batch is worth at least its best single point.
    for (int i = 0; i < 3; ++i)
        CHECK(QExpectedImprovement(sampler, context(best, false)).value(X) >=
              QExpectedImprovement(sampler, context(best, false)).value(X.row(i)));
}

TEST_CASE(
    "Pathwise gradients of every Monte-Carlo function equal finite differences of the fixed-sample value") {
    auto model = std::make_shared<test::ToyModel>(3);
    auto sampler = std::make_shared<GaussianSampler>(model, test::normal_samples(64, 4, 11));
    Eigen::MatrixXd X(3, 3);
    X << 0.31, 0.72, 0.18, 0.52, 0.41, 0.66, 0.83, 0.12, 0.47;
    const double best = model->posterior(X, false).mean.maxCoeff();
    for (bool weighted : {false, true}) {
        int which = 0;
        for (const auto& a : all_mc(sampler, best, weighted)) {
            Eigen::MatrixXd g;
            a->value(X, &g);
            const Eigen::MatrixXd fd =
                test::finite_difference([&](const Eigen::MatrixXd& y) { return a->value(y); }, X, 1e-7);
            INFO("function " << which++ << " weighted " << weighted << "\n" << g << "\n--\n" << fd);
            CHECK((g - fd).norm() <= 1e-4 * std::max(1.0, fd.norm()));
        }
    }
}

TEST_CASE("qLogEI stays finite with a gradient where qEI is exactly zero") {
    auto model = std::make_shared<test::ToyModel>(3);
    auto sampler = std::make_shared<GaussianSampler>(model, test::normal_samples(128, 2, 13));
    Eigen::MatrixXd X(2, 3);
    X << 0.3, 0.7, 0.2, 0.6, 0.1, 0.8;
    const double best = model->posterior(X, false).mean.maxCoeff() + 10.0;  // > 20 sigma above
    Eigen::MatrixXd g_ei, g_lei;
    CHECK(QExpectedImprovement(sampler, context(best, false)).value(X, &g_ei) == 0.0);
    CHECK(g_ei.norm() == 0.0);
    const double v = QLogExpectedImprovement(sampler, context(best, false)).value(X, &g_lei);
    CHECK(std::isfinite(v));
    CHECK(g_lei.allFinite());
    CHECK(g_lei.norm() > 0.0);
}

TEST_CASE("An outcome constraint's probability equals the Gaussian interval mass, with its gradient") {
    auto model = std::make_shared<test::ToyModel>(3);
    Eigen::MatrixXd X(2, 3);
    X << 0.3, 0.7, 0.2, 0.6, 0.1, 0.8;
    const Posterior p = model->posterior(X, false);
    OutcomeConstraint two_sided(model, 0.5, 1.2);
    OutcomeConstraint upper_only(model, -std::numeric_limits<double>::infinity(), 1.0);
    const Eigen::VectorXd pr = two_sided.probability_valid(X);
    for (int i = 0; i < 2; ++i) {
        const double s = std::sqrt(p.covariance(i, i));
        CHECK(pr(i) == Approx(normal_cdf((1.2 - p.mean(i)) / s) - normal_cdf((0.5 - p.mean(i)) / s)));
        CHECK(upper_only.probability_valid(X)(i) == Approx(normal_cdf((1.0 - p.mean(i)) / s)));
    }
    for (const OutcomeConstraint* c : {&two_sided, &upper_only}) {
        Eigen::MatrixXd g;
        c->probability_valid(X, &g);
        for (int i = 0; i < 2; ++i) {
            const Eigen::MatrixXd fd = test::finite_difference(
                [&](const Eigen::MatrixXd& y) { return c->probability_valid(y)(0); }, X.row(i));
            CHECK((g.row(i) - fd).norm() <= 1e-6);
        }
    }
}

TEST_CASE("The Cholesky adjoint equals finite differences of a scalar function of the factor") {
    const Eigen::MatrixXd A = test::normal_samples(4, 4, 21);
    const Eigen::MatrixXd Sigma = A * A.transpose() + Eigen::MatrixXd::Identity(4, 4);
    const Eigen::MatrixXd W = test::normal_samples(4, 4, 22);
    auto f = [&](const Eigen::MatrixXd& S) {
        const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(S).matrixL();
        return (L.cwiseProduct(W)).sum();
    };
    const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(Sigma).matrixL();
    const Eigen::MatrixXd bar = cholesky_adjoint(L, W);
    // Symmetric perturbation E_ab + E_ba: directional derivative equals <bar, E>.
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b <= a; ++b) {
            Eigen::MatrixXd E = Eigen::MatrixXd::Zero(4, 4);
            E(a, b) = 1;
            E(b, a) = 1;
            const double h = 1e-6;
            const double fd = (f(Sigma + h * E) - f(Sigma - h * E)) / (2 * h);
            CHECK(bar.cwiseProduct(E).sum() == Approx(fd).epsilon(1e-6).margin(1e-9));
        }
}

TEST_CASE("Batched Monte-Carlo candidate values equal value() per batch, and screening ranks alike") {
    auto model = std::make_shared<test::ToyModel>(3);
    auto sampler = std::make_shared<GaussianSampler>(model, test::normal_samples(256, 4, 9));
    const int q = 3, n = 40;  // 40 batches: more than one chunk, the last one partial
    Eigen::MatrixXd C = Eigen::MatrixXd::Random(n * q, 3) * 0.5;
    C.array() += 0.5;
    const double best = model->posterior(C.topRows(1), false).mean(0);
    for (bool w : {false, true}) {
        for (const auto& a : all_mc(sampler, best, w)) {
            const Eigen::VectorXd v = a->values(C, q), s = a->screen_values(C, q);
            REQUIRE(v.size() == n);
            REQUIRE(s.size() == n);
            double max_diff = 0.0, mean_abs = 0.0;
            for (int i = 0; i < n; ++i) {
                max_diff = std::max(max_diff, std::abs(v(i) - a->value(C.middleRows(i * q, q))));
                mean_abs += std::abs(v(i)) / n;
            }
            CHECK(max_diff <= 1e-9 * std::max(1.0, mean_abs));
            // The 64-sample screen is an estimate of the same value: close, and best batches agree.
            Eigen::Index top_v, top_s;
            v.maxCoeff(&top_v);
            s.maxCoeff(&top_s);
            CHECK(std::abs(v(top_v) - v(top_s)) <= 0.1 * std::max(1.0, std::abs(v(top_v))));
        }
    }
    CHECK_THROWS(QLogExpectedImprovement(sampler, context(best, false)).values(C.topRows(5), q));
}
