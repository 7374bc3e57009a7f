#include <catch2/catch.hpp>
#include <cmath>

#include "core/acquisition/validity_quadrature.h"
#include "core/classifier/dirichlet_classifier.h"
#include "core/error.h"
#include "core/sampling/sobol.h"
#include "core/sampling/uniform.h"

using namespace alignd;
using namespace alignd::acquisition;

namespace {
std::vector<int> disc_labels(const Eigen::MatrixXd& X) {
    std::vector<int> l;
    for (Eigen::Index i = 0; i < X.rows(); ++i)
        l.push_back((X.row(i) - Eigen::RowVector2d(0.5, 0.45)).norm() < 0.3 ? 1 : 0);
    return l;
}
}  // namespace

TEST_CASE("The Gauss-Hermite rule integrates normal moments exactly up to degree 2n - 1") {
    Eigen::VectorXd z, w;
    gauss_hermite_normal(8, z, w);
    CHECK(w.sum() == Approx(1.0).epsilon(1e-13));
    // E[Z^k] = (k - 1)!! for even k, 0 for odd k.
    double double_factorial = 1.0;
    for (int k = 0; k <= 15; ++k) {
        const double moment = (w.array() * z.array().pow(k)).sum();
        if (k % 2 == 1) {
            CHECK(moment == Approx(0.0).margin(1e-6));  // round-off of terms up to 4^15
        } else {
            if (k >= 2) double_factorial *= (k - 1);
            CHECK(moment == Approx(double_factorial).epsilon(1e-10));
        }
    }
    CHECK_THROWS_AS(gauss_hermite_normal(0, z, w), InvalidInput);
}

TEST_CASE("Validity by quadrature equals the classifier's Monte-Carlo probability, with its gradient") {
    const Eigen::MatrixXd X = sampling::sobol(48, 2, 5);
    classifier::DirichletClassifierOptions co;
    co.num_samples = 4096;  // a tight Monte-Carlo reference
    classifier::DirichletClassifier clf(2, co);
    clf.train(X, disc_labels(X));
    const ValidityQuadrature quad(clf, 1);
    const Eigen::MatrixXd Xt = sampling::uniform(200, 2, 11);
    const Eigen::VectorXd p_mc = clf.probability_valid(Xt), p_q = quad.probability_valid(Xt);
    const double max_diff = (p_mc - p_q).cwiseAbs().maxCoeff();
    INFO("max |p_quadrature - p_monte_carlo| = " << max_diff);
    CHECK(max_diff < 2e-3);
    CHECK(p_q.minCoeff() < 0.2);  // the test points cover both classes
    CHECK(p_q.maxCoeff() > 0.8);

    Eigen::MatrixXd Xq(3, 2), G;
    Xq << 0.2, 0.5, 0.75, 0.4, 0.5, 0.5;
    quad.probability_valid(Xq, &G);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 2; ++j) {
            Eigen::MatrixXd Xp = Xq, Xm = Xq;
            Xp(i, j) += 1e-6;
            Xm(i, j) -= 1e-6;
            const double fd = (quad.probability_valid(Xp)(i) - quad.probability_valid(Xm)(i)) / 2e-6;
            CHECK(G(i, j) == Approx(fd).epsilon(1e-4).margin(1e-7));
        }
    classifier::DirichletClassifierOptions three;
    three.num_classes = 3;
    classifier::DirichletClassifier clf3(2, three);
    CHECK_THROWS_AS(ValidityQuadrature(clf3, 1), InvalidInput);
}
