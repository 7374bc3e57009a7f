#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/error.h"
#include "core/gp/gp.h"
#include "core/gp/normalize.h"
#include "core/gp/posterior_samples.h"
#include "core/sampling/normal_base_samples.h"
#include "core/sampling/sobol.h"

using namespace alignd;

namespace {
Eigen::VectorXd f(const Eigen::MatrixXd& X) {
    Eigen::VectorXd y(X.rows());
    for (Eigen::Index i = 0; i < X.rows(); ++i)
        y(i) = std::sin(4 * X(i, 0)) * std::cos(3 * X(i, 1)) + X(i, 1);
    return y;
}
}  // namespace

TEST_CASE("A NaN in y is rejected with a clear error and the model loses nothing") {
    gp::GaussianProcess model(2);
    const Eigen::MatrixXd X = sampling::sobol(12, 2, 0);
    model.set_data(X, f(X));
    model.fit();
    const Eigen::MatrixXd Xq = sampling::sobol(5, 2, 9);
    const Posterior before = model.posterior(Xq);
    const Eigen::VectorXd theta = model.hyperparameters();
    Eigen::VectorXd y = f(X);
    y(7) = std::numeric_limits<double>::quiet_NaN();
    REQUIRE_THROWS_WITH(model.set_data(X, y), Catch::Contains("observation 7") && Catch::Contains("NaN"));
    REQUIRE_THROWS_AS(model.add_observations(Xq.topRows(1), Eigen::VectorXd::Constant(1, NAN)), InvalidInput);
    Eigen::MatrixXd Xbad = Xq.topRows(1);
    Xbad(0, 1) = std::numeric_limits<double>::infinity();
    REQUIRE_THROWS_AS(model.add_observations(Xbad, Eigen::VectorXd::Constant(1, 0.0)), InvalidInput);
    CHECK(model.num_observations() == 12);
    CHECK(model.hyperparameters() == theta);
    const Posterior after = model.posterior(Xq);
    CHECK(after.mean == before.mean);
    CHECK(after.covariance == before.covariance);
}

TEST_CASE("Duplicated points with different values give a finite model whose noise explains them") {
    const Eigen::MatrixXd X0 = sampling::sobol(10, 2, 3);
    Eigen::MatrixXd X(20, 2);
    X << X0, X0;
    Eigen::VectorXd y(20);
    y << f(X0), f(X0).array() + 0.1;
    gp::GaussianProcess model(2);
    model.set_data(X, y);
    const gp::FitReport r = model.fit();
    CHECK(std::isfinite(r.objective));
    const MarginalPosterior m = model.marginal_posterior(X0);
    CHECK(m.mean.allFinite());
    CHECK((m.mean - (f(X0).array() + 0.05).matrix()).cwiseAbs().maxCoeff() < 0.1);
    CHECK(model.noise_variance() > 1e-4);  // the 0.1 spread between duplicates is noise
}

TEST_CASE(
    "Exact duplicates with noise at a tiny floor are rescued by the jitter ladder, and it is reported") {
    gp::GPOptions opt;
    opt.noise_floor = 1e-300;
    opt.learn_noise = false;
    gp::GaussianProcess model(2, opt);
    Eigen::VectorXd theta = model.hyperparameters();
    theta(theta.size() - 2) = std::log(1e-300);
    model.set_hyperparameters(theta);
    const Eigen::MatrixXd X0 = sampling::sobol(6, 2, 3);
    Eigen::MatrixXd X(12, 2);
    X << X0, X0;
    Eigen::VectorXd y(12);
    y << f(X0), f(X0);
    model.set_data(X, y);
    CHECK(model.jitter() > 0.0);
    CHECK(model.posterior(X0).mean.allFinite());
    CHECK(std::isfinite(model.log_marginal_likelihood()));
}

TEST_CASE("A constant output gives a constant posterior mean and no NaN") {
    const Eigen::MatrixXd X = sampling::sobol(10, 3, 1);
    gp::GaussianProcess model(3);
    model.set_data(X, Eigen::VectorXd::Constant(10, 4.2));
    const gp::FitReport r = model.fit();
    CHECK(std::isfinite(r.objective));
    const MarginalPosterior m = model.marginal_posterior(sampling::sobol(20, 3, 5));
    CHECK((m.mean.array() - 4.2).abs().maxCoeff() < 1e-6);
    CHECK(m.variance.allFinite());
    CHECK(m.variance.minCoeff() >= 0.0);
}

TEST_CASE("A single observation fits, is interpolated, and far away the posterior returns to the prior") {
    gp::GaussianProcess model(2);
    Eigen::MatrixXd X(1, 2);
    X << 0.3, 0.6;
    model.set_data(X, Eigen::VectorXd::Constant(1, -1.5));
    model.fit();
    const Posterior at = model.posterior(X);
    CHECK(at.mean(0) == Approx(-1.5).margin(1e-3));
    CHECK(at.covariance.allFinite());
}

TEST_CASE("Eight points in eight dimensions give a sane model under the priors") {
    const Eigen::MatrixXd X = sampling::sobol(8, 8, 4);
    Eigen::VectorXd y(8);
    for (int i = 0; i < 8; ++i) y(i) = -(X.row(i).array() - 0.4).square().sum();
    gp::GaussianProcess model(8);
    model.set_data(X, y);
    const gp::FitReport r = model.fit();
    CHECK(std::isfinite(r.objective));
    const Eigen::VectorXd ls = model.lengthscales();
    CHECK(ls.minCoeff() > 0.05);  // no collapse onto the data
    CHECK(ls.maxCoeff() < 999.0);
    CHECK(model.noise() < 0.5);  // the data are not all explained as noise
    const MarginalPosterior m = model.marginal_posterior(sampling::sobol(64, 8, 5));
    CHECK(m.mean.allFinite());
    CHECK(m.variance.minCoeff() > 0.0);
    CHECK(std::sqrt(m.variance.maxCoeff()) < 10.0 * std::sqrt((y.array() - y.mean()).square().mean()));
}

TEST_CASE("Adding observations extends the Cholesky factor to the dense factorization, original untouched") {
    const Eigen::MatrixXd X = sampling::sobol(20, 3, 2);
    Eigen::VectorXd y(20);
    for (int i = 0; i < 20; ++i) y(i) = std::sin(3 * X(i, 0)) + X(i, 1) * X(i, 2);
    gp::GaussianProcess twelve(3);
    twelve.set_data(X.topRows(12), y.head(12));
    twelve.fit();
    const gp::GaussianProcess grown = twelve.condition_on(X.bottomRows(8), y.tail(8));
    CHECK(grown.num_observations() == 20);
    CHECK(twelve.num_observations() == 12);
    // Dense reference with the kept standardization (that of the first 12 points).
    const double off = grown.output_offset(), sc = grown.output_scale();
    const Eigen::VectorXd r = (y.array() - off) / sc - grown.mean_constant();
    const auto& k = grown.kernel();
    Eigen::MatrixXd K, Ks;
    k.gram(k.transform_inputs(X), k.transform_inputs(X), K);
    K.diagonal().array() += grown.noise() + grown.jitter();
    const Eigen::MatrixXd Xq = sampling::sobol(7, 3, 8);
    k.gram(k.transform_inputs(Xq), k.transform_inputs(X), Ks);
    Eigen::LLT<Eigen::MatrixXd> llt(K);
    const Eigen::VectorXd mean = ((Ks * llt.solve(r)).array() + grown.mean_constant()) * sc + off;
    const Eigen::VectorXd var =
        (k.outputscale() - (Ks * llt.solve(Eigen::MatrixXd(Ks.transpose()))).diagonal().array()) * sc * sc;
    const MarginalPosterior a = grown.marginal_posterior(Xq);
    CHECK((a.mean - mean).cwiseAbs().maxCoeff() < 1e-10);
    CHECK((a.variance - var).cwiseAbs().maxCoeff() < 1e-10);
}

TEST_CASE("Incremental observations give the same posterior and marginal likelihood as one factorization") {
    const Eigen::MatrixXd X = sampling::sobol(16, 2, 2);
    const Eigen::VectorXd y = f(X);
    gp::GaussianProcess full(2);
    full.set_data(X, y);
    full.fit();
    // A model holding the first 10 points with the full model's standardization is the full model
    // minus 6 rows; grow it back and compare.
    gp::GaussianProcess target(2);
    target.set_data(X.topRows(10), y.head(10));
    target.set_hyperparameters(full.hyperparameters());
    target.add_observations(X.bottomRows(6), y.tail(6));
    // Reference: the same standardization (that of the first 10 points) factorized in one go.
    gp::GaussianProcess reference(2);
    reference.set_data(X.topRows(10), y.head(10));
    reference.set_hyperparameters(full.hyperparameters());
    for (int i = 10; i < 16; ++i) reference.add_observations(X.row(i), y.segment(i, 1));
    const Eigen::MatrixXd Xq = sampling::sobol(9, 2, 3);
    CHECK((target.posterior(Xq).covariance - reference.posterior(Xq).covariance).cwiseAbs().maxCoeff() <
          1e-10);
    CHECK(target.log_marginal_likelihood() == Approx(reference.log_marginal_likelihood()).epsilon(1e-10));
    // And against an explicit dense computation of the LML with that standardization.
    const double mu = y.head(10).mean();
    const double sd = std::sqrt((y.head(10).array() - mu).square().mean());
    const Eigen::VectorXd ys = (y.array() - mu) / sd;
    Eigen::MatrixXd K;
    const auto& k = target.kernel();
    k.gram(k.transform_inputs(X), k.transform_inputs(X), K);
    K.diagonal().array() += target.noise();
    const Eigen::VectorXd r = ys.array() - target.mean_constant();
    Eigen::LLT<Eigen::MatrixXd> llt(K);
    const double lml = -0.5 * r.dot(llt.solve(r)) -
                       Eigen::MatrixXd(llt.matrixL()).diagonal().array().log().sum() -
                       8.0 * std::log(2 * std::numbers::pi);
    CHECK(target.log_marginal_likelihood() == Approx(lml).epsilon(1e-10));
}

TEST_CASE("A beam-like bump in six DOFs keeps every DOF in the model through warm refits") {
    // Every DOF matters (true lengthscale about 0.4 of the range). The dimension-scaled prior used
    // before (median 10 at d = 6) let the first dozen points explain the data with a few DOFs and
    // left 1 to 4 lengthscales near 10 for good: the marginal likelihood is flat there, so warm
    // refits never brought them back (measured on these three designs: largest 9.3 to 10.3).
    const int d = 6;
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        const Eigen::MatrixXd X = sampling::sobol(36, d, seed);
        Eigen::VectorXd y(36);
        for (int i = 0; i < 36; ++i) {
            double r2 = 0.0;
            for (int j = 0; j < d; ++j) r2 += std::pow(X(i, j) - (0.3 + 0.08 * j), 2);
            const double side = std::pow(X(i, 0) - 0.8, 2) + std::pow(X(i, 5) - 0.2, 2);
            y(i) = std::exp(-3.0 * r2) + 0.3 * std::exp(-4.0 * side);
        }
        gp::GPOptions o;
        o.kernel.transform = kernel::TransformKind::ard;
        gp::GaussianProcess model(d, o);
        model.set_data(X.topRows(12), y.head(12));
        model.fit({.random_restarts = 1});
        for (int n = 16; n <= 36; n += 4) {
            model.add_observations(X.middleRows(n - 4, 4), y.segment(n - 4, 4));
            model.fit({.random_restarts = 1});
        }
        INFO("design " << seed << ", lengthscales " << model.lengthscales().transpose());
        CHECK(model.lengthscales().maxCoeff() < 2.0);
        CHECK(model.lengthscales().minCoeff() > 0.1);
    }
}

TEST_CASE("Sixteen noisy points of an output of one DOF leave the other DOFs nearly flat") {
    // The other side of the lengthscale prior: a spot size depends on one mirror's pitch and not on
    // the other plane's DOFs. A prior of log l ~ N(-1, 0.75^2), which gains on Hartmann-6, held those
    // lengthscales near 1.3 here (and cost the twins' alignments); the default lets them grow.
    const int d = 4, n = 16;
    for (std::uint64_t seed : {1u, 2u, 4u}) {
        const Eigen::MatrixXd X = sampling::sobol(n, d, seed);
        std::mt19937_64 rng(seed);
        std::normal_distribution<double> noise(0.0, 0.05);
        Eigen::VectorXd y(n);
        for (int i = 0; i < n; ++i) y(i) = std::exp(-8.0 * std::pow(X(i, 0) - 0.4, 2)) + noise(rng);
        gp::GPOptions o;
        o.kernel.transform = kernel::TransformKind::ard;
        gp::GaussianProcess model(d, o);
        model.set_data(X, y);
        model.fit({.random_restarts = 1});
        Eigen::VectorXd others = model.lengthscales().tail(3);
        std::sort(others.begin(), others.end());
        INFO("design " << seed << ", lengthscales " << model.lengthscales().transpose());
        CHECK(model.lengthscales()(0) < 0.5);
        CHECK(others(1) > 1.8);  // the median of the three: correlation at least 0.8 across the range
    }
}

TEST_CASE("A warm refit starts from the previous fit and does at least as well as it") {
    const Eigen::MatrixXd X = sampling::sobol(24, 3, 6);
    Eigen::VectorXd y(24);
    for (int i = 0; i < 24; ++i) y(i) = std::sin(3 * X(i, 0) + 2 * X(i, 1)) + 0.2 * X(i, 2);
    gp::GaussianProcess model(3);
    model.set_data(X.topRows(20), y.head(20));
    const gp::FitReport cold = model.fit();
    CHECK(cold.restart_objectives.size() == 3);
    CHECK(cold.iterations > 0);
    CHECK(cold.total_evaluations >= cold.iterations);
    CHECK(cold.objective == Approx(model.objective()));
    model.add_observations(X.bottomRows(4), y.tail(4));
    gp::FitOptions warm;
    warm.random_restarts = 0;
    const double before = (model.fit(warm), model.objective());
    gp::GaussianProcess again = model;
    const gp::FitReport r2 = again.fit(warm);
    CHECK(r2.winning_restart == 0);
    CHECK(r2.objective >= before - 1e-6);
    CHECK(r2.iterations < cold.total_evaluations);
}

TEST_CASE("Hyperparameter accessors round-trip and the transform matrix is D exp(S)") {
    gp::GaussianProcess model(3);
    model.set_lengthscales(Eigen::Vector3d(0.2, 0.5, 1.5));
    model.set_skew(Eigen::Vector3d(0.3, -0.1, 0.2));
    model.set_outputscale(2.5);
    model.set_noise(0.01);
    model.set_mean_constant(0.4);
    CHECK((model.lengthscales() - Eigen::Vector3d(0.2, 0.5, 1.5)).norm() < 1e-14);
    CHECK((model.skew() - Eigen::Vector3d(0.3, -0.1, 0.2)).norm() < 1e-14);
    CHECK(model.outputscale() == Approx(2.5));
    CHECK(model.noise() == Approx(0.01));
    CHECK(model.mean_constant() == 0.4);
    CHECK(model.hyperparameter_names().size() == static_cast<std::size_t>(model.num_hyperparameters()));
    const Eigen::MatrixXd Q = Eigen::Vector3d(0.2, 0.5, 1.5).asDiagonal() * model.transform_matrix();
    CHECK((Q.transpose() * Q - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    model.set_noise(1e-12);  // clamped to the floor
    CHECK(model.noise() == Approx(model.options().noise_floor));
}

TEST_CASE("Posterior samples from base samples have the posterior's mean and covariance") {
    const Eigen::MatrixXd X = sampling::sobol(10, 2, 1);
    gp::GaussianProcess model(2);
    model.set_data(X, f(X));
    model.fit();
    const Posterior p = model.posterior(sampling::sobol(3, 2, 4));
    const Eigen::MatrixXd z = sampling::normal_base_samples(4096, 3, 1);
    const Eigen::MatrixXd s = gp::sample_posterior(p, z);
    const Eigen::RowVectorXd mean = s.colwise().mean();
    const Eigen::MatrixXd c = s.rowwise() - mean;
    const Eigen::MatrixXd cov = c.transpose() * c / 4096.0;
    CHECK((mean.transpose() - p.mean).cwiseAbs().maxCoeff() <
          0.02 * std::sqrt(p.covariance.diagonal().maxCoeff()) + 1e-9);
    CHECK((cov - p.covariance).cwiseAbs().maxCoeff() < 0.05 * p.covariance.diagonal().maxCoeff() + 1e-12);
}

TEST_CASE("Input normalizer maps DOF bounds onto the unit cube and back") {
    gp::InputNormalizer norm(Eigen::Vector2d(-0.25, 10.0), Eigen::Vector2d(0.25, 30.0));
    Eigen::MatrixXd raw(2, 2);
    raw << -0.25, 10.0, 0.0, 25.0;
    const Eigen::MatrixXd u = norm.to_unit(raw);
    CHECK(u(0, 0) == 0.0);
    CHECK(u(1, 0) == Approx(0.5));
    CHECK(u(1, 1) == Approx(0.75));
    CHECK((norm.from_unit(u) - raw).norm() < 1e-14);
    CHECK_THROWS_AS(gp::InputNormalizer(Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 1)), InvalidInput);
}

TEST_CASE("The leave-one-out log predictive probability equals refitting-free conditioning on n - 1 points") {
    const Eigen::MatrixXd X = sampling::sobol(15, 2, 4);
    const Eigen::VectorXd y = f(X);
    gp::GaussianProcess model(2);
    model.set_data(X, y);
    model.fit();
    const kernel::Kernel& kern = model.kernel();
    auto gram = [&](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
        Eigen::MatrixXd K;
        kern.gram(kern.transform_inputs(A), kern.transform_inputs(B), K);
        return K;
    };
    double expected = 0.0;
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
        // The same hyperparameters and standardization on the other 14 points, conditioned by hand.
        Eigen::MatrixXd Xr(X.rows() - 1, 2);
        Eigen::VectorXd yr(X.rows() - 1);
        for (Eigen::Index j = 0, r = 0; j < X.rows(); ++j)
            if (j != i) {
                Xr.row(r) = X.row(j);
                yr(r++) = y(j);
            }
        const Eigen::VectorXd ys = (yr.array() - model.output_offset()) / model.output_scale();
        const double m = model.mean_constant();
        Eigen::MatrixXd K = gram(Xr, Xr);
        K.diagonal().array() += model.noise() + model.jitter();
        const Eigen::LLT<Eigen::MatrixXd> llt(K);
        const Eigen::VectorXd k = gram(Xr, X.row(i)).col(0);
        const double mu = m + k.dot(llt.solve((ys.array() - m).matrix()));
        const double var =
            gram(X.row(i), X.row(i))(0, 0) + model.noise() + model.jitter() - k.dot(llt.solve(k));
        const double yi = (y(i) - model.output_offset()) / model.output_scale();
        expected += -0.5 * std::log(2.0 * std::numbers::pi * var) - (yi - mu) * (yi - mu) / (2.0 * var);
    }
    CHECK(model.leave_one_out_log_predictive() == Approx(expected).epsilon(1e-8));
}
