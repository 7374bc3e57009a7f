// Quality labels: each fires on its case, with a reason an operator can read, and on no clean frame.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>

#include "core/imaging/analyzer.h"
#include "tests/core/imaging/synthetic.h"

using namespace alignd::imaging;
namespace syn = alignd::test::imaging;

namespace {

syn::FrameSpec base_frame(std::uint64_t seed) {
    syn::FrameSpec f;
    f.width = 240;
    f.height = 200;
    f.seed = seed;
    syn::SpotSpec s;
    s.x = 118.4;
    s.y = 97.7;
    s.sigma_major = 9;
    s.sigma_minor = 6;
    s.angle = 0.4;
    s.amplitude = 4000;
    f.spots = {s};
    return f;
}

BeamStats run(const syn::FrameSpec& f, const AnalysisOptions& o = {}) {
    const auto img = syn::quantize<std::uint16_t>(syn::render(f));
    return analyze(view(img.data(), f.width, f.height), o);
}

int fired_count(const BeamStats& s) {
    int n = 0;
    for (const auto& l : s.labels) n += l.fired;
    return n;
}

}  // namespace

TEST_CASE("No quality label fires on clean frames") {
    std::vector<syn::FrameSpec> frames;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) frames.push_back(base_frame(seed));
    auto small = base_frame(4);
    small.spots[0].sigma_major = small.spots[0].sigma_minor = 1.6;
    frames.push_back(small);
    auto ramp = base_frame(5);
    ramp.gradient_x = 0.5;
    ramp.gradient_y = 0.3;
    frames.push_back(ramp);
    auto hot = base_frame(6);
    hot.hot_fraction = 0.001;
    hot.dead_rows = {20};
    frames.push_back(hot);
    auto faint = base_frame(7);
    faint.spots[0].amplitude = syn::amplitude_for_snr(12, faint.background, faint.read_noise);
    frames.push_back(faint);
    for (const auto& f : frames) {
        const BeamStats s = run(f);
        CAPTURE(f.seed, s.reasons(), s.snr, s.beam_pixels, s.spots);
        CHECK(fired_count(s) == 0);
        CHECK(s.valid);
        CHECK(s.reasons().empty());
    }
}

TEST_CASE("saturated fires on a beam whose core clips at full scale, with the count in its reason") {
    auto f = base_frame(1);
    f.spots[0].amplitude = 90000;  // clipped at 65535
    const BeamStats s = run(f);
    CAPTURE(s.reasons());
    CHECK(s.has(Label::saturated));
    CHECK(!s.valid);
    CHECK(fired_count(s) == 1);
    CHECK_THAT(std::string(s.label(Label::saturated).text()),
               Catch::Contains("at or above the saturation level 65535"));
    // A configured level below full scale (a 12-bit camera in a 16-bit container).
    auto g = base_frame(2);
    g.spots[0].amplitude = 4500;
    AnalysisOptions twelve_bit;
    twelve_bit.saturation_level = 4095;
    g.full_scale = 4095;
    CHECK(run(g, twelve_bit).has(Label::saturated));
    CHECK(!run(g).has(Label::saturated));
}

TEST_CASE("clipped fires when the beam touches the ROI edge") {
    auto f = base_frame(1);
    f.spots[0].x = 6;  // partly outside the frame on the left
    const BeamStats s = run(f);
    CAPTURE(s.reasons());
    CHECK(s.has(Label::clipped));
    CHECK_THAT(std::string(s.label(Label::clipped).text()), Catch::Contains("left edge"));
    CHECK(!s.valid);
    // The same beam inside a ROI that cuts it at the bottom.
    auto g = base_frame(2);
    AnalysisOptions o;
    o.roi = Roi{40, 20, 160, 85};  // ends at y = 105, the spot centre is at 97.7
    const BeamStats r = run(g, o);
    CAPTURE(r.reasons());
    CHECK(r.has(Label::clipped));
    CHECK_THAT(std::string(r.label(Label::clipped).text()), Catch::Contains("bottom edge"));
}

TEST_CASE("multiple_spots fires on a second weaker spot and its effect is configurable") {
    auto f = base_frame(3);
    syn::SpotSpec second = f.spots[0];
    second.x = 190;
    second.y = 60;
    second.amplitude = 1200;  // 30 % of the main spot
    f.spots.push_back(second);
    const BeamStats s = run(f);
    CAPTURE(s.reasons());
    CHECK(s.has(Label::multiple_spots));
    CHECK(s.spots == 2);
    CHECK(!s.valid);
    CHECK_THAT(std::string(s.label(Label::multiple_spots).text()),
               Catch::Contains("2 spots") && Catch::Contains("(190, 60)"));
    // A spectrometer expects several reflections until it is aligned: warn keeps the frame valid.
    AnalysisOptions warn;
    warn.on(Label::multiple_spots) = LabelEffect::warn;
    const BeamStats w = run(f, warn);
    CHECK(w.has(Label::multiple_spots));
    CHECK(w.valid);
    AnalysisOptions ignore;
    ignore.on(Label::multiple_spots) = LabelEffect::ignore;
    const BeamStats i = run(f, ignore);
    CHECK(!i.has(Label::multiple_spots));
    CHECK(i.valid);
}

TEST_CASE("no_beam fires on an empty frame, hot pixels or not, and names the SNR") {
    auto f = base_frame(4);
    f.spots.clear();
    for (double hot : {0.0, 0.001}) {
        f.hot_fraction = hot;
        const BeamStats s = run(f);
        CAPTURE(hot, s.reasons(), s.snr);
        CHECK(s.has(Label::no_beam));
        CHECK(!s.valid);
        CHECK(fired_count(s) == 1);  // shape labels are not evaluated without a beam
        CHECK_THAT(std::string(s.label(Label::no_beam).text()), Catch::Contains("below min_snr 8"));
    }
}

TEST_CASE("too_few_pixels fires on a spot smaller than a pixel") {
    auto f = base_frame(5);
    f.spots[0].sigma_major = f.spots[0].sigma_minor = 0.6;
    f.spots[0].amplitude = 400;
    AnalysisOptions o;
    o.reject_bad_pixels = false;  // a sub-pixel spot is indistinguishable from a hot pixel
    const BeamStats s = run(f, o);
    CAPTURE(s.reasons(), s.beam_pixels, s.snr);
    CHECK(s.has(Label::too_few_pixels));
    CHECK(!s.valid);
    CHECK_THAT(std::string(s.label(Label::too_few_pixels).text()), Catch::Contains("min_beam_pixels 8"));
}
