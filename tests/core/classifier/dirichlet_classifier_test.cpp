#include <catch2/catch.hpp>

#include <cmath>

#include "core/classifier/dirichlet_classifier.h"
#include "core/error.h"
#include "core/sampling/sobol.h"
#include "core/sampling/uniform.h"

using namespace alignd;

namespace {
struct Disc {
    Eigen::RowVector2d centre;
    double radius;
    int label(const Eigen::RowVectorXd& x) const { return (x - centre).norm() < radius ? 1 : 0; }
    std::vector<int> labels(const Eigen::MatrixXd& X) const {
        std::vector<int> l;
        for (Eigen::Index i = 0; i < X.rows(); ++i) l.push_back(label(X.row(i)));
        return l;
    }
};
const Disc kDisc{Eigen::RowVector2d(0.5, 0.45), 0.3};
std::vector<int> labels_of(const Eigen::MatrixXd& X) {
    return kDisc.labels(X);
}

// Mean held-out accuracy over Sobol designs (seeds 0 .. designs-1, not selected) of 64 points,
// checking each design's accuracy and Brier score on the way.
double disc_accuracy(const Disc& disc, int designs, double min_accuracy) {
    const Eigen::MatrixXd Xt = sampling::uniform(2000, 2, 7);
    const std::vector<int> truth = disc.labels(Xt);
    double mean_accuracy = 0.0, mean_brier = 0.0;
    for (int seed = 0; seed < designs; ++seed) {
        const Eigen::MatrixXd X = sampling::sobol(64, 2, static_cast<std::uint64_t>(seed));
        classifier::DirichletClassifier clf(2);
        clf.train(X, disc.labels(X));
        const Eigen::VectorXd p = clf.probability_valid(Xt);
        int correct = 0;
        double brier = 0.0;
        for (Eigen::Index i = 0; i < Xt.rows(); ++i) {
            correct += ((p(i) > 0.5 ? 1 : 0) == truth[static_cast<std::size_t>(i)]);
            brier += std::pow(p(i) - truth[static_cast<std::size_t>(i)], 2);
        }
        const double accuracy = correct / 2000.0;
        brier /= 2000.0;
        WARN("disc of radius " << disc.radius << ", 64 Sobol points (seed " << seed << "): held-out accuracy "
                               << accuracy << ", Brier score " << brier);
        CHECK(accuracy >= min_accuracy);
        CHECK(brier < 0.1);
        mean_accuracy += accuracy / designs;
        mean_brier += brier / designs;
        const Eigen::MatrixXd P = clf.probabilities(Xt.topRows(10));
        CHECK((P.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-12);
    }
    WARN("disc of radius " << disc.radius << ": mean held-out accuracy " << mean_accuracy
                           << ", mean Brier score " << mean_brier);
    return mean_accuracy;
}
}  // namespace

TEST_CASE(
    "Dirichlet classifier learns a disc-shaped valid region from 64 Sobol points (95 percent held out)") {
    // The target, as the mean over four scrambled Sobol designs (seeds 0-3, not selected).
    // Measured with class GPs sharing their hyperparameters: 97.2, 91.6, 96.0, 95.9 % (mean 95.2 %;
    // seeds 4-11: 95.3, 95.2, 96.2, 95.8, 97.0, 94.8, 97.6, 94.8 %). Design 1 has no valid point
    // within 0.05 of the boundary and the model's boundary sits inside the disc there (the majority
    // class wins ties near a convex region), so a per-design 95 % is not met by every design.
    CHECK(disc_accuracy(kDisc, 4, 0.90) >= 0.95);
}

TEST_CASE("Dirichlet classifier keeps a small valid region (disc of radius 0.2) from 64 Sobol points") {
    // 12.6 % of the domain valid. With separately fitted class GPs the valid class's GP took a
    // shorter lengthscale than the invalid class's and the region shrank (mean 89 %, from 86.5 %);
    // shared hyperparameters: 96.1, 96.0, 95.5, 98.0 %.
    CHECK(disc_accuracy(Disc{Eigen::RowVector2d(0.45, 0.5), 0.2}, 4, 0.94) >= 0.95);
}

TEST_CASE("Dirichlet classifier gradient of the valid probability equals finite differences") {
    const Eigen::MatrixXd X = sampling::sobol(32, 2, 3);
    classifier::DirichletClassifier clf(2);
    clf.train(X, labels_of(X));
    Eigen::MatrixXd Xq(3, 2);
    Xq << 0.2, 0.5, 0.75, 0.4, 0.5, 0.5;
    Eigen::MatrixXd G;
    clf.probability_valid(Xq, &G);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 2; ++j) {
            Eigen::MatrixXd Xp = Xq, Xm = Xq;
            Xp(i, j) += 1e-6;
            Xm(i, j) -= 1e-6;
            const double fd = (clf.probability_valid(Xp)(i) - clf.probability_valid(Xm)(i)) / 2e-6;
            CHECK(G(i, j) == Approx(fd).epsilon(1e-4).margin(1e-7));
        }
}

TEST_CASE("Dirichlet classifier separates three classes, and is uniform before training") {
    classifier::DirichletClassifierOptions opt;
    opt.num_classes = 3;
    opt.valid_class = 2;
    classifier::DirichletClassifier clf(2, opt);
    CHECK((clf.probabilities(Eigen::MatrixXd::Constant(2, 2, 0.5)).array() - 1.0 / 3).abs().maxCoeff() <
          1e-15);
    auto label = [](const Eigen::RowVectorXd& x) { return x(0) < 0.33 ? 0 : (x(0) < 0.66 ? 1 : 2); };
    const Eigen::MatrixXd X = sampling::sobol(48, 2, 2);
    std::vector<int> l;
    for (Eigen::Index i = 0; i < X.rows(); ++i) l.push_back(label(X.row(i)));
    clf.train(X, l);
    const Eigen::MatrixXd Xt = sampling::uniform(500, 2, 3);
    const std::vector<int> pred = clf.predict(Xt);
    int correct = 0;
    for (Eigen::Index i = 0; i < Xt.rows(); ++i)
        correct += pred[static_cast<std::size_t>(i)] == label(Xt.row(i));
    CHECK(correct / 500.0 >= 0.9);
    CHECK(clf.probability_valid(Eigen::RowVector2d(0.9, 0.5))(0) > 0.8);
}

TEST_CASE("Dirichlet classifier with only valid observations predicts valid, and bad labels are rejected") {
    const Eigen::MatrixXd X = sampling::sobol(8, 2, 1);
    classifier::DirichletClassifier clf(2);
    clf.train(X, std::vector<int>(8, 1));
    CHECK(clf.probability_valid(Eigen::RowVector2d(0.3, 0.3))(0) > 0.9);
    std::vector<int> bad(8, 1);
    bad[3] = 2;
    REQUIRE_THROWS_WITH(clf.train(X, bad), Catch::Contains("observation 3"));
    CHECK(clf.num_observations() == 8);
}
