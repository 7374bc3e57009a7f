#include <catch2/catch.hpp>

#include "core/error.h"
#include "core/linalg/solve.h"

TEST_CASE("solve_spd solves a symmetric positive-definite system through Eigen") {
    Eigen::MatrixXd A(3, 3);
    A << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
    const Eigen::VectorXd x_true = Eigen::Vector3d(1.0, -2.0, 0.5);
    const Eigen::VectorXd x = alignd::linalg::solve_spd(A, A * x_true);
    CHECK((x - x_true).norm() < 1e-12);
}

TEST_CASE("solve_spd rejects an indefinite matrix with its size in the message") {
    Eigen::MatrixXd A(2, 2);
    A << 1, 2, 2, 1;
    REQUIRE_THROWS_WITH(alignd::linalg::solve_spd(A, Eigen::Vector2d(1, 1)),
                        Catch::Contains("2x2") && Catch::Contains("not positive definite"));
}
