#include <catch2/catch.hpp>

#include "core/error.h"
#include "core/gp/gp.h"
#include "core/gp/jitter_cholesky.h"
#include "core/sampling/sobol.h"

using namespace alignd;

TEST_CASE("The jitter ladder factorizes a singular kernel matrix with the smallest jitter that works") {
    // Three duplicated inputs: K = a^2 * ones, rank one; no noise.
    const Eigen::MatrixXd K = Eigen::MatrixXd::Constant(3, 3, 2.0);
    Eigen::MatrixXd L;
    const double jitter = gp::jitter_cholesky(K, Eigen::VectorXd::Zero(3), 1, L);
    CHECK(jitter > 0.0);
    CHECK(jitter <= 2e-3);
    const Eigen::MatrixXd A = K + jitter * Eigen::MatrixXd::Identity(3, 3);
    CHECK((L * L.transpose() - A).norm() <= 1e-12 * A.norm());
    CHECK(L.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));
    // A well-conditioned matrix needs none.
    CHECK(gp::jitter_cholesky(K, Eigen::VectorXd::Constant(3, 1.0), 1, L) == 0.0);
}

TEST_CASE("A Cholesky failure after the jitter ladder names n, d and the conditioning of K") {
    // Indefinite beyond any jitter rung (eigenvalues -1 and 1 around a mean diagonal of 0.5).
    Eigen::MatrixXd K(2, 2);
    K << 1.5, 0.0, 0.0, -1.0;
    Eigen::MatrixXd L;
    try {
        gp::jitter_cholesky(K, Eigen::VectorXd::Zero(2), 3, L);
        FAIL("no exception");
    } catch (const NumericalError& e) {
        const std::string what = e.what();
        INFO(what);
        CHECK_THAT(what, Catch::Contains("n = 2 observations") && Catch::Contains("d = 3 dimensions") &&
                             Catch::Contains("eigenvalues of K in [-1, 1.5]") &&
                             Catch::Contains("condition number inf") && Catch::Contains("jitter"));
    }
}

TEST_CASE("A GP whose kernel matrix is not finite refuses the data with the sizes named, and loses nothing") {
    gp::GaussianProcess model(2);
    const Eigen::MatrixXd X = sampling::sobol(6, 2, 1);
    model.set_data(X, X.col(0) + X.col(1));
    // Finite inputs whose squared distances overflow: the Matern kernel evaluates inf * 0.
    const Eigen::MatrixXd huge = 1e200 * sampling::sobol(4, 2, 2);
    try {
        model.set_data(huge, Eigen::VectorXd::Ones(4));
        FAIL("no exception");
    } catch (const NumericalError& e) {
        const std::string what = e.what();
        INFO(what);
        CHECK_THAT(what, Catch::Contains("n = 4 observations") && Catch::Contains("d = 2 dimensions") &&
                             Catch::Contains("NaN or inf"));
    }
    CHECK(model.num_observations() == 6);
    CHECK(model.train_inputs() == X);
    CHECK(std::isfinite(model.log_marginal_likelihood()));
}
