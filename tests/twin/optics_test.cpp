#include "twin/optics.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace alignd::twin;

TEST_CASE("At the design alignment the KB pair focuses the secondary source to a few microns") {
    const Optics optics;
    const Beam b = optics.trace({});
    CHECK(b.transmission > 0.3);
    CHECK(b.ssa_transmission > b.transmission);
    CHECK(b.sigma_x * 1e3 < 5.0);
    CHECK(b.sigma_y * 1e3 < 5.0);
    CHECK(std::abs(b.cx) < 1e-4);
    CHECK(std::abs(b.cy) < 1e-4);
    CHECK(std::isfinite(log_power_density(b)));
}

TEST_CASE("A KB pitch error steers the beam by twice the angle over the mirror-to-sample distance") {
    const Optics optics;
    const BeamlineDesign& d = optics.design();
    for (double pitch : {-1e-4, 5e-5, 2e-4}) {
        OpticsError v;
        v.kbv.pitch = pitch;
        // Unfolded frame: the steering is -2 pitch; q = z_sample - z_mirror.
        CHECK(optics.trace(v).cy == Approx(-2.0 * pitch * (d.z_sample - d.kbv.z)).margin(2e-4));
        OpticsError h;
        h.kbh.pitch = pitch;
        CHECK(optics.trace(h).cx == Approx(-2.0 * pitch * (d.z_sample - d.kbh.z)).margin(2e-4));
    }
}

TEST_CASE("A pitch error moves the focus off the sample, so the spot grows with the error") {
    const Optics optics;
    double last_y = optics.trace({}).sigma_y, last_x = optics.trace({}).sigma_x;
    for (double pitch : {5e-5, 1e-4, 2e-4}) {
        OpticsError e;
        e.kbv.pitch = pitch;
        e.kbh.pitch = pitch;
        const Beam b = optics.trace(e);
        CHECK(b.sigma_y > 1.1 * last_y);
        CHECK(b.sigma_x > 1.1 * last_x);
        last_y = b.sigma_y;
        last_x = b.sigma_x;
    }
}

TEST_CASE("Translating a KB mirror walks the beam off the mirror's length") {
    const Optics optics;
    const double t0 = optics.trace({}).transmission;
    OpticsError e;
    e.kbv.trans = 0.25;
    const double quarter = optics.trace(e).transmission;
    e.kbv.trans = 1.0;
    const double off = optics.trace(e).transmission;
    CHECK(quarter < 0.8 * t0);
    CHECK(off < 0.1 * t0);
    OpticsError h;
    h.kbh.trans = -1.0;
    CHECK(optics.trace(h).transmission < 0.1 * t0);
}

TEST_CASE("The secondary source aperture clips the toroid's image") {
    const Optics optics;
    const double open = optics.trace({}).ssa_transmission;
    OpticsError e;
    e.toroid.pitch = 10e-6;  // 10 urad steers the image 0.1 mm across a 50 um aperture
    CHECK(optics.trace(e).ssa_transmission < 0.01 * open);
    BeamlineDesign wide;
    wide.ssa_half_x = wide.ssa_half_y = 10.0;
    CHECK(Optics(wide).trace({}).ssa_transmission > 0.99);
}

TEST_CASE("KB pitch and translation are degenerate along pitch = trans / (2 f0)") {
    // Focus depends on pitch - trans / (2 f0) (twin/optics.cpp): along that line the spot keeps its
    // size while the same step across it defocuses; a latent kernel sees a long lengthscale along it.
    const Optics optics;
    const double f0 = optics.design().kbv.f0;
    const double s0 = optics.trace({}).sigma_y;
    for (double t : {-0.2, -0.1, 0.1, 0.2}) {
        OpticsError along, across;
        along.kbv.trans = t;
        along.kbv.pitch = t / (2.0 * f0);
        across.kbv.trans = t;
        across.kbv.pitch = -t / (2.0 * f0);
        const double sa = optics.trace(along).sigma_y, sc = optics.trace(across).sigma_y;
        CHECK(sa == Approx(s0).epsilon(0.03));
        CHECK(sc > 2.0 * s0);
        CHECK(log_power_density(optics.trace(along)) - log_power_density(optics.trace(across)) > 0.5);
    }
}

TEST_CASE("Toroid pitch and translation cancel at the aperture along trans = -2 q pitch / (q/p - 1)") {
    // At the SSA the image moves by trans (q/p - 1) - 2 q pitch: -0.5 trans - 1e4 pitch here.
    const Optics optics;
    const BeamlineDesign& d = optics.design();
    const double q = d.z_ssa - d.toroid.z, p = d.toroid.z;
    const double open = optics.trace({}).ssa_transmission;
    for (double pitch : {-3e-6, 3e-6}) {
        OpticsError along, alone;
        alone.toroid.pitch = pitch;
        along.toroid.pitch = pitch;
        along.toroid.trans = 2.0 * q * pitch / (q / p - 1.0);
        CHECK(optics.trace(along).ssa_transmission == Approx(open).epsilon(0.03));
        CHECK(optics.trace(alone).ssa_transmission < 0.6 * open);
    }
}

TEST_CASE("Toroid yaw and horizontal translation steer the image sideways across the aperture") {
    const Optics optics;
    const double open = optics.trace({}).ssa_transmission;
    OpticsError yaw, ht;
    yaw.toroid.yaw = 2e-3;
    ht.toroid.htrans = 0.1;
    CHECK(optics.trace(yaw).ssa_transmission < 0.4 * open);
    CHECK(optics.trace(ht).ssa_transmission < 0.2 * open);
}

TEST_CASE("The inverse normal CDF inverts the normal CDF") {
    for (double p : {1e-6, 0.01, 0.2, 0.5, 0.7, 0.975, 1 - 1e-7}) {
        const double x = inverse_normal_cdf(p);
        CHECK(0.5 * std::erfc(-x / std::sqrt(2.0)) == Approx(p).epsilon(1e-7));
    }
    CHECK_THROWS(inverse_normal_cdf(0.0));
}
