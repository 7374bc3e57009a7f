#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/sampling/latin_hypercube.h"
#include "core/sampling/normal_base_samples.h"
#include "core/sampling/sobol.h"
#include "core/sampling/uniform.h"

using namespace alignd::sampling;

namespace {
// Reads "<tag> <ints...>\n<values>\n" blocks from tests/data/sobol_reference.txt.
struct Block {
    std::string tag;
    std::vector<double> header;
    std::vector<double> values;
};
std::vector<Block> read_reference() {
    std::ifstream in(std::string(ALIGND_SOURCE_DIR) + "/tests/data/sobol_reference.txt");
    REQUIRE(in.good());
    std::vector<Block> blocks;
    std::string line;
    while (std::getline(in, line)) {
        Block b;
        std::istringstream h(line);
        h >> b.tag;
        for (double v; h >> v;) b.header.push_back(v);
        std::getline(in, line);
        std::istringstream vs(line);
        for (double v; vs >> v;) b.values.push_back(v);
        blocks.push_back(b);
    }
    return blocks;
}
}  // namespace

TEST_CASE("Unscrambled Sobol points equal the published Joe-Kuo 6.21201 sequence (scipy, 21 and 40 dims)") {
    int checked = 0;
    for (const auto& b : read_reference()) {
        if (b.tag != "sobol") continue;
        const int d = static_cast<int>(b.header[0]), n = static_cast<int>(b.header[1]);
        const Eigen::MatrixXd p = sobol(n, d, 0, false);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < d; ++j) REQUIRE(p(i, j) == b.values[static_cast<std::size_t>(i * d + j)]);
        ++checked;
    }
    CHECK(checked == 2);
    CHECK(SobolSequence::max_dim() >= 21);
}

TEST_CASE("Scrambled Sobol points have lower centered discrepancy than uniform random at n = 256, d = 8") {
    double worst_sobol = 0.0, best_uniform = 1e300;
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
        worst_sobol = std::max(worst_sobol, centered_l2_discrepancy(sobol(256, 8, seed)));
        best_uniform = std::min(best_uniform, centered_l2_discrepancy(uniform(256, 8, seed)));
    }
    INFO("worst scrambled Sobol " << worst_sobol << ", best uniform " << best_uniform);
    CHECK(worst_sobol < best_uniform);
}

TEST_CASE("Centered L2 discrepancy equals scipy's qmc.discrepancy(method='CD')") {
    for (const auto& b : read_reference()) {
        if (b.tag != "discrepancy") continue;
        const int d = static_cast<int>(b.header[0]), n = static_cast<int>(b.header[1]);
        Eigen::MatrixXd p(n, d);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < d; ++j) p(i, j) = b.values[static_cast<std::size_t>(i * d + j)];
        CHECK(centered_l2_discrepancy(p) == Approx(b.header[2]).epsilon(1e-12));
    }
}

TEST_CASE("Scrambled Sobol is seeded, stays in the half-open unit cube and keeps one point per dyadic interval") {
    const Eigen::MatrixXd a = sobol(64, 5, 7), b = sobol(64, 5, 7), c = sobol(64, 5, 8);
    CHECK(a == b);
    CHECK(a != c);
    CHECK(a.minCoeff() >= 0.0);
    CHECK(a.maxCoeff() < 1.0);
    // A (0, m, 1)-net in every coordinate survives the linear scramble: each of the 64 intervals
    // [k/64, (k+1)/64) holds exactly one point.
    for (int j = 0; j < 5; ++j) {
        std::set<int> cells;
        for (int i = 0; i < 64; ++i) cells.insert(static_cast<int>(a(i, j) * 64));
        CHECK(cells.size() == 64);
    }
}

TEST_CASE("Sobol skip continues the sequence where draw would and reset restarts it") {
    SobolSequence s(6, true, 3);
    const Eigen::MatrixXd all = s.draw(40);
    SobolSequence t(6, true, 3);
    t.skip(25);
    CHECK(t.draw(15) == all.bottomRows(15));
    t.reset();
    CHECK(t.draw(5) == all.topRows(5));
}

TEST_CASE("Sobol rejects dimensions outside its direction-number table") {
    CHECK_THROWS_AS(SobolSequence(0), alignd::InvalidInput);
    CHECK_THROWS_AS(SobolSequence(SobolSequence::max_dim() + 1), alignd::InvalidInput);
}

TEST_CASE("Latin hypercube puts exactly one point in each stratum of every dimension, seeded") {
    const Eigen::MatrixXd p = latin_hypercube(50, 4, 11);
    for (int j = 0; j < 4; ++j) {
        std::set<int> strata;
        for (int i = 0; i < 50; ++i) strata.insert(static_cast<int>(p(i, j) * 50));
        CHECK(strata.size() == 50);
    }
    CHECK(p == latin_hypercube(50, 4, 11));
    CHECK(p != latin_hypercube(50, 4, 12));
}

TEST_CASE("Uniform points are seeded and lie in the half-open unit cube") {
    const Eigen::MatrixXd p = uniform(1000, 3, 5);
    CHECK(p == uniform(1000, 3, 5));
    CHECK(p.minCoeff() >= 0.0);
    CHECK(p.maxCoeff() < 1.0);
    CHECK(p.mean() == Approx(0.5).margin(0.02));
}

TEST_CASE("Inverse normal CDF inverts Phi to near machine precision over (1e-300, 1 - 1e-16)") {
    for (double p : {1e-300, 1e-20, 1e-8, 0.001, 0.02425, 0.1, 0.3, 0.5, 0.7, 0.975, 0.999, 1.0 - 1e-12}) {
        const double x = inverse_normal_cdf(p);
        const double back = 0.5 * std::erfc(-x / std::sqrt(2.0));
        CHECK(back == Approx(p).epsilon(1e-13));
    }
    CHECK(inverse_normal_cdf(0.5) == 0.0);
    CHECK(std::isinf(inverse_normal_cdf(0.0)));
}

TEST_CASE("Normal base samples are finite, seeded and have standard-normal moments") {
    const Eigen::MatrixXd z = normal_base_samples(1024, 4, 2);
    REQUIRE(z.allFinite());
    CHECK(z == normal_base_samples(1024, 4, 2));
    for (int j = 0; j < 4; ++j) {
        CHECK(z.col(j).mean() == Approx(0.0).margin(0.01));
        CHECK((z.col(j).array().square().mean()) == Approx(1.0).margin(0.02));
    }
}
