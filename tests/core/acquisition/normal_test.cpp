#include <catch2/catch.hpp>
#include <cmath>

#include "core/acquisition/normal.h"

using namespace alignd::acquisition;

TEST_CASE("log-EI h equals log of h where h is representable, for z from -30 to 6") {
    for (double z = -30.0; z <= 6.0; z += 0.37) {
        const double h = ei_h(z);
        REQUIRE(h > 0.0);
        CHECK(log_ei_h(z) == Approx(std::log(h)).epsilon(1e-9));
    }
}

TEST_CASE("log-EI h stays finite and decreasing where EI underflows to zero") {
    double previous = log_ei_h(-30.0);
    for (double z : {-40.0, -41.0, -100.0, -1e3, -1e5, -1e8}) {
        CHECK(ei_h(z) == 0.0);
        const double l = log_ei_h(z);
        CHECK(std::isfinite(l));
        CHECK(l < previous);
        previous = l;
        // Asymptotically h(z) ~ phi(z) / z^2.
        CHECK(l ==
              Approx(-0.5 * z * z - 0.5 * std::log(2 * M_PI) - 2 * std::log(-z) + std::log1p(-3 / (z * z)))
                  .epsilon(1e-6));
        CHECK(std::isfinite(dlog_ei_h(z)));
        // Phi(z) / h(z) ~ |z| (1 + 2 / z^2).
        CHECK(dlog_ei_h(z) == Approx(-z * (1 + 2 / (z * z))).epsilon(1e-4));
    }
}

TEST_CASE("The derivative of log h matches finite differences across the branches") {
    for (double z : {-60.0, -39.9, -20.0, -6.0, -1.5, -1.0, -0.5, 0.0, 2.0, 7.0}) {
        const double h = 1e-6 * std::max(1.0, std::abs(z));
        const double fd = (log_ei_h(z + h) - log_ei_h(z - h)) / (2 * h);
        CHECK(dlog_ei_h(z) == Approx(fd).epsilon(1e-5));
    }
}

TEST_CASE("erfcx equals exp(x^2) erfc(x) on both sides of the continued-fraction switch") {
    for (double x : {0.0, 0.5, 2.0, 4.9, 5.0, 5.1, 8.0, 20.0}) {
        const long double ref =
            std::exp(static_cast<long double>(x) * x) * std::erfc(static_cast<long double>(x));
        CHECK(erfcx(x) == Approx(static_cast<double>(ref)).epsilon(1e-12));
    }
}

TEST_CASE("log Phi is accurate in the far lower tail") {
    for (double z : {-3.0, -6.0, -10.0, -30.0}) {
        const long double ref = std::log(0.5L * std::erfc(-static_cast<long double>(z) / std::sqrt(2.0L)));
        CHECK(log_normal_cdf(z) == Approx(static_cast<double>(ref)).epsilon(1e-12));
    }
    CHECK(std::isfinite(log_normal_cdf(-1e5)));
}

TEST_CASE("log fatplus is a smooth ReLU: close to max(x, 0) with a gradient everywhere") {
    const double tau = 1e-3;
    CHECK(std::exp(log_fatplus(0.5, tau)) == Approx(0.5).epsilon(1e-3));
    CHECK(std::exp(log_fatplus(-0.5, tau)) < 1e-8);
    for (double x : {-10.0, -0.1, -1e-3, 0.0, 1e-3, 0.2}) {
        double d = 0.0;
        log_fatplus(x, tau, &d);
        const double h = 1e-7 * std::max(1e-3, std::abs(x));
        const double fd = (log_fatplus(x + h, tau) - log_fatplus(x - h, tau)) / (2 * h);
        CHECK(d > 0.0);
        CHECK(d == Approx(fd).epsilon(1e-5));
    }
}
