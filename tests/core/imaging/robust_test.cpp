// robust::quantile's radix selection against std::nth_element's order statistic.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/imaging/robust.h"

namespace {

// The definition the radix selection replaced: nth_element's s[k], then the tie interpolation.
double reference_quantile(std::vector<float> s, double q) {
    const std::size_t n = s.size();
    const std::size_t k = std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n - 1) + 0.5));
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
    const float v = s[k];
    std::size_t below = 0, equal = 0;
    for (float x : s) {
        below += x < v;
        equal += x == v;
    }
    if (equal <= 1) return v;
    const double frac =
        (q * static_cast<double>(n) - static_cast<double>(below)) / static_cast<double>(equal);
    return static_cast<double>(v) + std::clamp(frac, 0.0, 1.0) - 0.5;
}

}  // namespace

TEST_CASE("quantile equals the nth_element order statistic on ties, negatives, zeros and wide ranges") {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal(0, 1);
    for (int trial = 0; trial < 60; ++trial) {
        const std::size_t n = 1 + rng() % 5000;
        std::vector<float> s(n);
        for (float& v : s) {
            switch (trial % 4) {
                case 0:  // integer camera counts with ties
                    v = static_cast<float>(std::round(100 + 10 * normal(rng)));
                    break;
                case 1:  // signed residuals, with signed zeros
                    v = static_cast<float>(normal(rng));
                    if (rng() % 7 == 0) v = (rng() % 2) ? 0.0f : -0.0f;
                    break;
                case 2:  // many decades
                    v = static_cast<float>(std::exp(20 * normal(rng)) * ((rng() % 2) ? 1 : -1));
                    break;
                default:  // a few distinct values, infinities
                    v = static_cast<float>(static_cast<int>(rng() % 3) - 1);
                    if (rng() % 50 == 0) v = (rng() % 2) ? INFINITY : -INFINITY;
            }
        }
        for (double q : {0.0, 0.05, 0.2, 0.5, 0.77, 1.0}) {
            std::vector<float> work = s;
            INFO("trial " << trial << ", n " << n << ", q " << q);
            const double got = alignd::imaging::robust::quantile(work, q);
            const double want = reference_quantile(s, q);
            CHECK((got == want || (std::isnan(got) && std::isnan(want))));
        }
    }
}

TEST_CASE("clipped_mean's early stop at a fixed point gives the full iterations' result bit for bit") {
    // The definition: `iterations` sequential clip-and-average passes, no early stop.
    auto reference = [](const std::vector<float>& s, double center, double sigma, int iterations) {
        for (int it = 0; it < iterations; ++it) {
            const double lo = center - 3 * sigma, hi = center + 3 * sigma;
            double sum = 0;
            std::size_t count = 0;
            for (float v : s) {
                if (v >= lo && v <= hi) {
                    sum += v;
                    ++count;
                }
            }
            if (count == 0) break;
            center = sum / static_cast<double>(count);
        }
        return center;
    };
    std::mt19937_64 rng(11);
    std::normal_distribution<double> normal(0, 1);
    for (std::size_t n : {7u, 500u, 20000u}) {
        std::vector<float> ints(n), shifted(n), fine(n);
        for (std::size_t i = 0; i < n; ++i) {
            const double v = std::round(100 + 10 * normal(rng));
            ints[i] = static_cast<float>(v);
            shifted[i] = static_cast<float>(v) - 100.37f;
            fine[i] = static_cast<float>(normal(rng));
        }
        for (const auto* s : {&ints, &shifted, &fine}) {
            for (int iterations : {1, 3, 10}) {
                for (double start : {0.0, 0.3, 100.0}) {
                    CAPTURE(n, iterations, start);
                    CHECK(alignd::imaging::robust::clipped_mean(*s, start, 10.0, 3, iterations) ==
                          reference(*s, start, 10.0, iterations));
                }
            }
        }
    }
}
