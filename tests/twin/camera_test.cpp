#include "twin/camera.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.h"

using namespace alignd::twin;

namespace {
CameraConfig small(int bits = 16) {
    CameraConfig c;
    c.width = 320;
    c.height = 240;
    c.bits = bits;
    return c;
}
}  // namespace

TEST_CASE("A frame has the configured size and depth and never exceeds full scale") {
    const Optics optics;
    const Beam beam = optics.trace({}, true);
    std::mt19937_64 rng(3);
    for (int bits : {12, 16}) {
        const CameraModel cam(small(bits));
        const Frame f = cam.acquire(beam, optics.design(), 0.05, rng);
        CHECK(f.width == 320);
        CHECK(f.height == 240);
        CHECK(f.pixels.size() == 320u * 240u);
        std::uint16_t mx = 0;
        for (auto v : f.pixels) mx = std::max(mx, v);
        CHECK(mx <= cam.full_scale());
        // The beam's peak sits well inside the range at the default exposure.
        CHECK(mx > 0.2 * cam.full_scale());
    }
    CHECK_THROWS_AS(CameraModel(CameraConfig{64, 48, 14}), alignd::InvalidInput);
}

TEST_CASE("Without beam a frame is the pedestal with its gradient, read noise and a few hot pixels") {
    const Optics optics;
    const CameraModel cam(small());
    std::mt19937_64 rng(5);
    const Frame f = cam.acquire(optics.trace({}, true), optics.design(), 0.05, rng, FrameFault::no_beam);
    auto mean_box = [&](int c0, int r0) {
        double s = 0;
        for (int r = r0; r < r0 + 20; ++r)
            for (int c = c0; c < c0 + 20; ++c) s += f.at(c, r);
        return s / 400.0;
    };
    CHECK(mean_box(0, 0) == Approx(cam.pedestal(10, 10)).margin(5.0));
    CHECK(mean_box(300, 220) == Approx(cam.pedestal(310, 230)).margin(5.0));
    CHECK(mean_box(300, 0) - mean_box(0, 0) > 700.0);  // the gradient across
    double var = 0;
    for (int c = 100; c < 140; ++c) var += std::pow(f.at(c, 120) - cam.pedestal(c, 120), 2);
    CHECK(std::sqrt(var / 40.0) == Approx(cam.read_noise()).epsilon(0.35));
    int hot = 0;
    for (auto i : cam.hot_pixel_indices()) hot += f.pixels[i] > cam.background_threshold();
    CHECK(hot == static_cast<int>(cam.hot_pixel_indices().size()));
    CHECK(hot >= 3);
}

TEST_CASE("A long exposure saturates the peak at full scale") {
    const Optics optics;
    const CameraModel cam(small(12));
    std::mt19937_64 rng(7);
    const Frame f = cam.acquire(optics.trace({}, true), optics.design(), 1.0, rng);
    int at_full = 0;
    for (auto v : f.pixels) at_full += v == cam.full_scale();
    CHECK(at_full > 20);
}

TEST_CASE("Camera faults give empty, saturated and beamless frames") {
    const Optics optics;
    const CameraModel cam(small());
    std::mt19937_64 rng(9);
    const Beam beam = optics.trace({}, true);
    const Frame e = cam.acquire(beam, optics.design(), 0.05, rng, FrameFault::empty);
    const Frame s = cam.acquire(beam, optics.design(), 0.05, rng, FrameFault::saturated);
    CHECK(frame_stats(e, 0).max_value == 0);
    CHECK(frame_stats(s, 0).total == Approx(320.0 * 240.0 * cam.full_scale()));
}

TEST_CASE("Frame statistics leave out the masked hot pixels") {
    const Optics optics;
    const CameraModel cam(small());
    std::mt19937_64 rng(15);
    const Beam beam = optics.trace({}, true);
    const Frame f = cam.acquire(beam, optics.design(), 0.05, rng);
    const FrameStats raw = frame_stats(f, cam.background_threshold());
    const FrameStats masked = frame_stats(f, cam.background_threshold(), cam.hot_pixel_indices());
    CHECK(raw.sigma_x > 5.0 * masked.sigma_x);  // six hot pixels far from the beam dominate raw moments
    CHECK(masked.sigma_x == Approx(beam.sigma_x / cam.pixel_size()).epsilon(0.25));
}

TEST_CASE("A frame's statistics are what the model says: flux, centroid and size") {
    const Optics optics;
    const CameraModel cam(small());
    std::mt19937_64 rng(11);
    OpticsError err;
    err.kbv.pitch = -5e-5;  // off centre and defocused a little
    err.kbh.pitch = 4e-5;
    const Beam beam = optics.trace(err, true);
    Frame f = cam.acquire(beam, optics.design(), 0.05, rng);
    // Hot pixels are the analyzer's business; here they go back to the pedestal.
    for (auto i : cam.hot_pixel_indices())
        f.pixels[i] = static_cast<std::uint16_t>(
            cam.pedestal(static_cast<int>(i % f.width), static_cast<int>(i / f.width)));
    const FrameStats st = frame_stats(f, cam.background_threshold());
    const double px = cam.pixel_size();
    CHECK(st.centroid_x == Approx(cam.column_of(beam.cx)).margin(0.3));
    CHECK(st.centroid_y == Approx(cam.row_of(beam.cy)).margin(0.3));
    // Background-subtracted moments in a window of +-8 sigma: pixel integration adds px^2 / 12.
    const double ex = std::sqrt(std::pow(beam.sigma_x / px, 2) + 1.0 / 12);
    const double ey = std::sqrt(std::pow(beam.sigma_y / px, 2) + 1.0 / 12);
    double w = 0, mx = 0, my = 0, vx = 0, vy = 0;
    for (int r = 0; r < f.height; ++r)
        for (int c = 0; c < f.width; ++c) {
            if (std::abs(c - st.centroid_x) > 8 * ex || std::abs(r - st.centroid_y) > 8 * ey) continue;
            const double q = f.at(c, r) - cam.pedestal(c, r);
            w += q;
            mx += q * c;
            my += q * r;
            vx += q * c * c;
            vy += q * r * r;
        }
    mx /= w;
    my /= w;
    CHECK(std::sqrt(vx / w - mx * mx) == Approx(ex).epsilon(0.05));
    CHECK(std::sqrt(vy / w - my * my) == Approx(ey).epsilon(0.05));
    // The Stats-like threshold trims the tails, never widens them.
    CHECK(st.sigma_x < ex);
    CHECK(st.sigma_x > 0.7 * ex);
    // Background-subtracted total = photons x gain.
    double signal = 0;
    for (int r = 0; r < f.height; ++r)
        for (int c = 0; c < f.width; ++c) signal += f.at(c, r) - cam.pedestal(c, r);
    CHECK(signal == Approx(beam.flux * 0.05 * cam.gain()).epsilon(0.02));
}

TEST_CASE("Where the beam misses the camera the frame holds no beam") {
    const Optics optics;
    const CameraModel cam(small());
    std::mt19937_64 rng(13);
    OpticsError err;
    err.kbv.pitch = 4e-4;  // 0.4 mm down, the camera sees +-0.3 mm
    const Beam beam = optics.trace(err, true);
    REQUIRE(beam.transmission > 0.1);
    const Frame f = cam.acquire(beam, optics.design(), 0.05, rng);
    const auto photons = cam.expected_photons(beam, optics.design(), 0.05);
    double sum = 0;
    for (double p : photons) sum += p;
    CHECK(sum == 0.0);
    int above = 0;
    for (std::size_t i = 0; i < f.pixels.size(); ++i) above += f.pixels[i] > cam.background_threshold();
    CHECK(above <= static_cast<int>(cam.hot_pixel_indices().size()));
}
