#include <algorithm>
#include <catch2/catch.hpp>
#include <numeric>
#include <random>

#include "core/routing/move_time.h"
#include "core/routing/route.h"

using namespace alignd::routing;

namespace {
MotionModel unequal_motors(int d, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.2, 2.0);
    MotionModel m = MotionModel::uniform(d, 1.0, 0.0, 0.0);
    for (int i = 0; i < d; ++i) {
        m.speed(i) = u(rng);
        m.acceleration(i) = 2.0 * u(rng);
        m.settle(i) = 0.1 * u(rng);
    }
    return m;
}

double brute_force(const Eigen::MatrixXd& P, const Eigen::VectorXd& start, const MotionModel& m) {
    std::vector<int> order(P.rows());
    std::iota(order.begin(), order.end(), 0);
    double best = std::numeric_limits<double>::infinity();
    do best = std::min(best, path_time(m, start, P, order));
    while (std::next_permutation(order.begin(), order.end()));
    return best;
}

bool is_permutation_of_n(std::vector<int> o, int n) {
    std::sort(o.begin(), o.end());
    for (int i = 0; i < n; ++i)
        if (o[i] != i) return false;
    return static_cast<int>(o.size()) == n;
}
}  // namespace

TEST_CASE("One motor's trapezoidal move time: cruise, triangular profile and no acceleration limit") {
    // v = 2, a = 4: cruise reached beyond D = v^2 / a = 1.
    CHECK(axis_move_time(3.0, 2.0, 4.0) == Approx(3.0 / 2.0 + 2.0 / 4.0));
    CHECK(axis_move_time(0.25, 2.0, 4.0) == Approx(2.0 * std::sqrt(0.25 / 4.0)));
    CHECK(axis_move_time(1.0, 2.0, 4.0) == Approx(1.0));  // both formulas agree at the switch
    CHECK(axis_move_time(1.0 - 1e-9, 2.0, 4.0) == Approx(1.0));
    CHECK(axis_move_time(3.0, 2.0, 0.0) == Approx(1.5));
}

TEST_CASE("A move lasts as long as its slowest motor plus the settle of the motors that move") {
    MotionModel m = MotionModel::uniform(3, 1.0);
    m.speed << 1.0, 0.1, 2.0;
    m.settle << 0.5, 0.2, 3.0;
    const Eigen::Vector3d a(0, 0, 0), b(1.0, 0.05, 0.0);
    // Motor 1: 1 s; motor 2: 0.5 s; motor 3 does not move, its settle does not count.
    CHECK(move_time(m, a, b) == Approx(1.0 + 0.5));
    CHECK(move_time(m, a, a) == 0.0);
}

TEST_CASE("Held-Karp routing equals brute force on random instances with unequal motors") {
    for (unsigned seed = 1; seed <= 12; ++seed) {
        const int n = 2 + static_cast<int>(seed % 6);  // 2 .. 7 points
        const int d = 1 + static_cast<int>(seed % 4);
        const MotionModel m = unequal_motors(d, seed);
        std::srand(seed);
        const Eigen::MatrixXd P = Eigen::MatrixXd::Random(n, d);
        const Eigen::VectorXd start = Eigen::VectorXd::Random(d);
        const std::vector<int> order = route_held_karp(P, start, m);
        REQUIRE(is_permutation_of_n(order, n));
        CHECK(path_time(m, start, P, order) == Approx(brute_force(P, start, m)).epsilon(1e-12));
    }
}

TEST_CASE("2-opt routing of larger batches returns a permutation no longer than the given order") {
    const MotionModel m = unequal_motors(8, 5);
    std::srand(3);
    for (int n : {13, 20, 30}) {
        const Eigen::MatrixXd P = Eigen::MatrixXd::Random(n, 8);
        const Eigen::VectorXd start = Eigen::VectorXd::Zero(8);
        const std::vector<int> order = route(P, start, m);
        REQUIRE(is_permutation_of_n(order, n));
        std::vector<int> given(n);
        std::iota(given.begin(), given.end(), 0);
        CHECK(path_time(m, start, P, order) < path_time(m, start, P, given));
    }
    // On exact-size instances 2-opt is near the optimum.
    const Eigen::MatrixXd P = Eigen::MatrixXd::Random(9, 8);
    const Eigen::VectorXd start = Eigen::VectorXd::Zero(8);
    CHECK(path_time(m, start, P, route_two_opt(P, start, m)) <=
          1.25 * path_time(m, start, P, route_held_karp(P, start, m)));
}

TEST_CASE("Routing handles zero and one point") {
    const MotionModel m = MotionModel::uniform(2, 1.0);
    CHECK(route(Eigen::MatrixXd(0, 2), Eigen::Vector2d(0, 0), m).empty());
    CHECK(route(Eigen::MatrixXd::Ones(1, 2), Eigen::Vector2d(0, 0), m) == std::vector<int>{0});
}
