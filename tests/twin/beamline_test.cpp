#include "twin/beamline.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "core/imaging/analyzer.h"
#include "twin/in_process.h"

using namespace alignd::twin;
namespace im = alignd::imaging;

namespace {
BeamlineOptions small(const std::string& variant, std::vector<double> start = {}) {
    BeamlineOptions o;
    o.variant = variant;
    o.camera.width = 320;
    o.camera.height = 240;
    o.start = std::move(start);
    return o;
}
im::BeamStats analyze(const Frame& f) {
    return im::analyze(im::view(f.pixels.data(), f.width, f.height));
}
// Moves every motor to x and lets them finish.
double move_all(Beamline& b, const std::vector<double>& x, double t) {
    for (std::size_t i = 0; i < b.dim(); ++i) REQUIRE(b.motor(i).move(x[i], t));
    for (int k = 0; k < 100000; ++k) {
        bool done = true;
        for (std::size_t i = 0; i < b.dim(); ++i) done = done && b.motor(i).dmov();
        if (done) break;
        b.advance(t += 0.01);
    }
    return t;
}
}  // namespace

TEST_CASE("Core imaging finds in a twin frame the model's flux, centroid and size") {
    Beamline b(small("kb4", {0.08, -0.06, -0.05, 0.02}));
    const Beam beam = b.beam();
    const Frame f = b.acquire(0.05);
    const im::BeamStats s = analyze(f);
    INFO(s.reasons());
    REQUIRE(s.valid);
    const CameraModel& cam = b.camera();
    const double px = cam.pixel_size();
    CHECK(s.flux == Approx(beam.flux * 0.05 * cam.gain()).epsilon(0.03));
    CHECK(s.centroid_x == Approx(cam.column_of(beam.cx)).margin(0.3));
    CHECK(s.centroid_y == Approx(cam.row_of(beam.cy)).margin(0.3));
    CHECK(s.sigma_x == Approx(std::sqrt(std::pow(beam.sigma_x / px, 2) + 1.0 / 12)).epsilon(0.08));
    CHECK(s.sigma_y == Approx(std::sqrt(std::pow(beam.sigma_y / px, 2) + 1.0 / 12)).epsilon(0.08));
    CHECK(s.rejected_pixels >= 3);  // the hot pixels
}

TEST_CASE("The camera's log power density is highest at the recorded optimum") {
    Beamline b(small("kb4"));
    const Variant& v = b.variant();
    auto measured = [&] {
        const im::BeamStats s = analyze(b.acquire(0.05));
        REQUIRE(s.valid);
        return std::log(s.flux) - std::log(s.sigma_x) - std::log(s.sigma_y);
    };
    const double at_start = measured();
    double t = move_all(b, v.optimum, 0.0);
    // The motors approached from below: the elements sit lash/2 under the readbacks.
    const double at_optimum = measured();
    CHECK(at_optimum > at_start + 0.3);
    CHECK(b.fitness() == Approx(v.optimum_fitness).margin(0.05));
    std::vector<double> off = v.optimum;
    off[0] += 0.05;
    move_all(b, off, t);
    CHECK(measured() < at_optimum);
}

TEST_CASE("A beam dump blanks the next frames, then the beam returns") {
    Beamline b(small("kb4"));
    b.dump_beam(2);
    CHECK(analyze(b.acquire(0.05)).has(im::Label::no_beam));
    CHECK(analyze(b.acquire(0.05)).has(im::Label::no_beam));
    CHECK(b.dumped_frames_left() == 0);
    CHECK(analyze(b.acquire(0.05)).valid);
}

TEST_CASE("In the corners of the tes8 box the beam misses the camera and imaging says so") {
    const Variant v = make_variant("tes8");
    std::vector<double> corner(v.dim(), 0.0);
    corner[v.index_of("kbv_pitch")] = -0.25;
    corner[v.index_of("kbv_trans")] = -0.25;
    Beamline b(small("tes8", corner));
    REQUIRE(b.beam().transmission > 0.05);  // the beam exists, just not on the camera
    const im::BeamStats s = analyze(b.acquire(0.05));
    CHECK_FALSE(s.valid);
}

TEST_CASE("Camera faults reach the analysis as saturated or empty frames") {
    Beamline b(small("kb4"));
    b.set_camera_fault(FrameFault::saturated);
    CHECK_FALSE(analyze(b.acquire(0.05)).valid);
    b.set_camera_fault(FrameFault::empty);
    CHECK_FALSE(analyze(b.acquire(0.05)).valid);
    b.set_camera_fault(FrameFault::none);
    CHECK(analyze(b.acquire(0.05)).valid);
}

TEST_CASE("The optics follow the elements, not the motor readbacks") {
    Beamline b(small("kb4"));
    const Variant& v = b.variant();
    double t = move_all(b, v.optimum, 0.0);
    const double from_below = b.fitness();
    std::vector<double> above = v.optimum;
    for (auto& x : above) x += 0.02;
    t = move_all(b, above, t);
    t = move_all(b, v.optimum, t);  // same readbacks, approached from above
    for (std::size_t i = 0; i < b.dim(); ++i) CHECK(b.motor(i).rbv() == Approx(v.optimum[i]).margin(1e-4));
    CHECK(b.fitness() != Approx(from_below).margin(1e-4));
    CHECK(b.element_positions()[0] - v.optimum[0] == Approx(0.5 * v.dofs[0].lash));
}

TEST_CASE("The in-process twin measures through core imaging and reports regret against the record") {
    const alignd::twin::InProcessTwin twin("kb4", 3);
    const Variant& v = twin.variant();
    const Measurement best = twin.measure(v.optimum, 1);
    REQUIRE(best.valid);
    CHECK(twin.regret(v.optimum) == Approx(0.0).margin(1e-6));
    CHECK(best.true_fitness == Approx(v.optimum_fitness).margin(1e-6));
    // The camera's fitness is in the model's units: it agrees with the truth to within the pixel
    // integration (px^2/12 on each variance) and the noise.
    CHECK(best.fitness == Approx(best.true_fitness).margin(0.15));
    const std::vector<double> start(v.dim(), 0.0);
    const Measurement first = twin.measure(start, 2);
    REQUIRE(first.valid);
    CHECK(twin.regret(start) > 0.5);
    CHECK(first.fitness == Approx(first.true_fitness).margin(0.15));
    CHECK(best.fitness > first.fitness);
    // The same noise seed gives the same frame.
    CHECK(twin.measure(start, 2).fitness == first.fitness);
    // Far off, the frame is invalid and says why.
    const Variant tes8 = make_variant("tes8");
    const alignd::twin::InProcessTwin wide("tes8", 3);
    std::vector<double> corner(tes8.dim(), 0.0);
    corner[tes8.index_of("kbv_pitch")] = -0.25;
    corner[tes8.index_of("kbv_trans")] = -0.25;
    const Measurement lost = wide.measure(corner, 4);
    CHECK_FALSE(lost.valid);
    CHECK_FALSE(lost.reason.empty());
    CHECK(std::isnan(lost.fitness));
}
