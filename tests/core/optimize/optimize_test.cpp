#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "core/acquisition/expected_mean.h"
#include "core/acquisition/log_expected_improvement.h"
#include "core/acquisition/q_log_expected_improvement.h"
#include "core/error.h"
#include "core/optimize/optimize_acquisition.h"
#include "tests/core/acquisition/toy_model.h"

using namespace alignd;
using namespace alignd::acquisition;
using optimize::Box;

namespace {
// p(valid) dips to ~0 within 0.3 of any listed point: a stand-in for fantasies that makes a
// sequential batch spread out.
class AvoidPoints : public ValidityModel {
public:
    AvoidPoints(int d, Eigen::MatrixXd points) : d_(d), points_(std::move(points)) {}
    int dim() const override { return d_; }
    Eigen::VectorXd probability_valid(const Eigen::MatrixXd& X,
                                      Eigen::MatrixXd* gradient = nullptr) const override {
        Eigen::VectorXd p = Eigen::VectorXd::Ones(X.rows());
        if (gradient) gradient->setZero(X.rows(), d_);
        for (Eigen::Index i = 0; i < X.rows(); ++i)
            for (Eigen::Index k = 0; k < points_.rows(); ++k) {
                const Eigen::RowVectorXd r = X.row(i) - points_.row(k);
                const double f = 1.0 - 0.999 * std::exp(-r.squaredNorm() / 0.09);
                if (gradient) {
                    gradient->row(i) = gradient->row(i) * f +
                                       p(i) * 0.999 * std::exp(-r.squaredNorm() / 0.09) * (2.0 / 0.09) * r;
                }
                p(i) *= f;
            }
        return p;
    }

private:
    int d_;
    Eigen::MatrixXd points_;
};

Box box3() {
    return Box{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Constant(3, 3.0)};
}
}  // namespace

TEST_CASE("Raw Sobol candidates plus L-BFGS find the interior maximum of the posterior mean") {
    auto model = std::make_shared<test::ToyModel>(3);
    ExpectedMean em(model, {});
    optimize::OptimizeOptions o;
    o.raw_candidates = 256;
    const auto r = optimize::optimize_joint(em, 1, box3(), o);
    for (int j = 0; j < 3; ++j) CHECK(r.X(0, j) == Approx(M_PI / 2).margin(1e-4));
    CHECK(r.value == Approx(model->posterior(r.X).mean(0)));
    CHECK(r.evaluations > 256);
}

TEST_CASE("Optimized points stay inside a restricted box") {
    auto model = std::make_shared<test::ToyModel>(3);
    ExpectedMean em(model, {});
    const Box small{Eigen::Vector3d(0.2, 0.2, 0.2), Eigen::Vector3d(0.5, 2.0, 0.6)};
    const auto r = optimize::optimize_joint(em, 1, small, {});
    CHECK(r.X(0, 0) == Approx(0.5));
    CHECK(r.X(0, 1) == Approx(M_PI / 2).margin(1e-4));
    CHECK(r.X(0, 2) == Approx(0.6));
    CHECK_THROWS_AS(small.intersect(Box{Eigen::Vector3d(0.7, 0, 0), Eigen::Vector3d(1, 1, 1)}), InvalidInput);
}

TEST_CASE("Joint qLogEI optimization returns a spread batch better than every raw candidate") {
    auto model = std::make_shared<test::ToyModel>(3);
    auto sampler = std::make_shared<GaussianSampler>(model, test::normal_samples(128, 4, 3));
    AcquisitionContext c;
    c.best_f = model->posterior(Eigen::RowVector3d(1.5, 1.5, 1.5)).mean(0);
    QLogExpectedImprovement qlei(sampler, c);
    optimize::OptimizeOptions o;
    o.raw_candidates = 128;
    o.restarts = 4;
    const auto r = optimize::optimize_joint(qlei, 4, box3(), o);
    REQUIRE(r.X.rows() == 4);
    CHECK((r.X.array() >= 0.0).all());
    CHECK((r.X.array() <= 3.0).all());
    Eigen::MatrixXd raw = (Eigen::MatrixXd::Random(4 * 64, 3).array() + 1.0) * 1.5;
    CHECK(r.value >= qlei.values(raw, 4).maxCoeff());
    CHECK(r.value == Approx(qlei.value(r.X)));
    for (int i = 0; i < 4; ++i)
        for (int k = i + 1; k < 4; ++k) CHECK((r.X.row(i) - r.X.row(k)).norm() > 1e-3);
}

TEST_CASE("Sequential greedy builds each point's acquisition from the points already chosen") {
    auto model = std::make_shared<test::ToyModel>(3);
    std::vector<int> seen;
    optimize::AcquisitionFactory factory =
        [&](const Eigen::MatrixXd& chosen) -> std::unique_ptr<Acquisition> {
        seen.push_back(static_cast<int>(chosen.rows()));
        AcquisitionContext c;
        c.best_f = 1.5;
        if (chosen.rows() > 0) c.weights = PointWeights({std::make_shared<AvoidPoints>(3, chosen)});
        return std::make_unique<LogExpectedImprovement>(model, c);
    };
    optimize::OptimizeOptions o;
    o.raw_candidates = 256;
    const auto r = optimize::optimize_sequential(factory, 3, box3(), o);
    CHECK(seen == std::vector<int>{0, 1, 2});
    REQUIRE(r.X.rows() == 3);
    for (int i = 0; i < 3; ++i)
        for (int k = i + 1; k < 3; ++k) CHECK((r.X.row(i) - r.X.row(k)).norm() > 0.2);
}

TEST_CASE("Successive halving of the restarts reaches the same maximum with fewer evaluations") {
    auto model = std::make_shared<test::ToyModel>(3);
    ExpectedMean em(model, {});
    optimize::OptimizeOptions all, halving;
    all.raw_candidates = halving.raw_candidates = 256;
    all.screen_evaluations = 0;      // every start runs the whole budget
    halving.screen_evaluations = 3;  // below what L-BFGS needs here, so the finalists continue
    halving.finalists = 2;
    const auto a = optimize::optimize_joint(em, 1, box3(), all);
    const auto h = optimize::optimize_joint(em, 1, box3(), halving);
    for (int j = 0; j < 3; ++j) CHECK(h.X(0, j) == Approx(M_PI / 2).margin(1e-4));
    CHECK(h.value == Approx(a.value).epsilon(1e-9));
    CHECK(h.value == Approx(em.value(h.X)));
    INFO("evaluations: all starts " << a.evaluations << ", halving " << h.evaluations);
    CHECK(h.evaluations < a.evaluations);
}
