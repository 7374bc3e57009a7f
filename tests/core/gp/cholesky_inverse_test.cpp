#include <catch2/catch.hpp>

#include <random>

#include "core/gp/cholesky_inverse.h"

using namespace alignd;

TEST_CASE("The inverse from the Cholesky factor equals K^-1 by triangular solves, for every size") {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::MatrixXd Kinv, scratch;
    for (int n : {1, 2, 5, 16, 17, 31, 64, 100, 128, 257}) {
        Eigen::MatrixXd A(n, n);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) A(i, j) = normal(rng);
        const Eigen::MatrixXd K = A * A.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
        Eigen::MatrixXd L = K.llt().matrixL();
        L.triangularView<Eigen::StrictlyUpper>().setConstant(7.0);  // must be ignored
        gp::cholesky_inverse(L, Kinv, scratch);
        const Eigen::MatrixXd expected = K.llt().solve(Eigen::MatrixXd::Identity(n, n));
        INFO("n = " << n);
        CHECK((Kinv - expected).norm() <= 1e-10 * expected.norm());
        CHECK((Kinv - Kinv.transpose()).norm() == 0.0);
    }
}
