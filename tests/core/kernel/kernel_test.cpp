#include <catch2/catch.hpp>

#include <cmath>

#include "core/error.h"
#include "core/kernel/kernel.h"

using namespace alignd::kernel;

TEST_CASE("The latent transform is D times a rotation: D^-1 T is orthogonal with determinant 1") {
    Transform tr(TransformKind::latent, 4);
    REQUIRE(tr.num_parameters() == 4 + 6);
    Eigen::VectorXd p(10);
    p << std::log(0.3), std::log(0.7), std::log(1.1), std::log(2.0), 0.4, -0.3, 0.8, 0.1, -0.6, 0.25;
    const Eigen::MatrixXd T = tr.matrix(p);
    const Eigen::Vector4d D(1 / 0.3, 1 / 0.7, 1 / 1.1, 1 / 2.0);
    const Eigen::MatrixXd Q = D.cwiseInverse().asDiagonal() * T;
    CHECK((Q.transpose() * Q - Eigen::MatrixXd::Identity(4, 4)).norm() < 1e-12);
    CHECK(Q.determinant() == Approx(1.0).epsilon(1e-12));
    const Eigen::MatrixXd S = tr.skew_matrix(p);
    CHECK((S + S.transpose()).norm() == 0.0);
}

TEST_CASE("Latent groups make S block-diagonal and the parameter count grows with the group sizes") {
    Transform tr(TransformKind::latent, 8, {{0, 1, 2}, {5, 7}});
    CHECK(tr.num_skew() == 3 + 1);
    Eigen::VectorXd p = Eigen::VectorXd::Zero(tr.num_parameters());
    p.tail(4) << 0.5, -0.4, 0.3, 0.9;
    const Eigen::MatrixXd T = tr.matrix(p);
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            const bool same_group = (i < 3 && j < 3) || ((i == 5 || i == 7) && (j == 5 || j == 7)) || i == j;
            if (!same_group) CHECK(T(i, j) == 0.0);
        }
    CHECK(T(5, 7) == Approx(std::sin(0.9)));
    CHECK(Transform(TransformKind::ard, 8).num_parameters() == 8);
    CHECK(Transform(TransformKind::isotropic, 8).num_parameters() == 1);
}

TEST_CASE("Latent groups that overlap or name a missing dimension are rejected") {
    CHECK_THROWS_AS(Transform(TransformKind::latent, 3, {{0, 1}, {1, 2}}), alignd::InvalidInput);
    CHECK_THROWS_AS(Transform(TransformKind::latent, 3, {{0, 3}}), alignd::InvalidInput);
    CHECK_THROWS_AS(radial_from_string("matern72"), alignd::InvalidInput);
}

TEST_CASE("Radial functions are 1 at 0, decreasing, and f'(r)/r matches finite differences") {
    for (Radial r : {Radial::matern12, Radial::matern32, Radial::matern52, Radial::rbf}) {
        CHECK(radial_value(r, 0.0) == 1.0);
        for (double x : {0.05, 0.4, 1.3, 3.0}) {
            const double h = 1e-6;
            const double fd = (radial_value(r, x + h) - radial_value(r, x - h)) / (2 * h);
            CHECK(radial_dvalue_over_r(r, x) * x == Approx(fd).epsilon(1e-7));
            CHECK(radial_value(r, x) < radial_value(r, x * 0.9));
        }
    }
}

TEST_CASE("Kernel gradient in x equals central finite differences for every radial function") {
    for (Radial r : {Radial::matern12, Radial::matern32, Radial::matern52, Radial::rbf}) {
        Kernel k({r, TransformKind::latent, {}}, 3);
        Eigen::VectorXd theta(1 + 3 + 3);
        theta << std::log(1.3), std::log(0.4), std::log(0.8), std::log(0.6), 0.3, -0.5, 0.2;
        k.set_hyperparameters(theta);
        Eigen::MatrixXd X2(4, 3);
        X2 << 0.1, 0.2, 0.3, 0.9, 0.5, 0.4, 0.3, 0.8, 0.1, 0.6, 0.6, 0.9;
        const Eigen::RowVector3d x(0.45, 0.35, 0.55);
        Eigen::MatrixXd G;
        k.gradient_x(k.transform_inputs(x), k.transform_inputs(X2), G);
        for (int j = 0; j < 3; ++j) {
            Eigen::RowVector3d xp = x, xm = x;
            xp(j) += 1e-6;
            xm(j) -= 1e-6;
            Eigen::MatrixXd Kp, Km;
            k.gram(k.transform_inputs(xp), k.transform_inputs(X2), Kp);
            k.gram(k.transform_inputs(xm), k.transform_inputs(X2), Km);
            for (int l = 0; l < 4; ++l) CHECK(G(l, j) == Approx((Kp(0, l) - Km(0, l)) / 2e-6).epsilon(1e-6));
        }
    }
}
