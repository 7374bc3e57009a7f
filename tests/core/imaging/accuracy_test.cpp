// Accuracy of the beam image analysis on synthetic frames of known truth (tests/core/imaging/synthetic.h).
// SNR here is the peak pixel's: amplitude over the total noise at the peak (photon + background + read).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "core/imaging/analyzer.h"
#include "tests/core/imaging/synthetic.h"

using namespace alignd::imaging;
namespace syn = alignd::test::imaging;

namespace {

struct Case {
    double sigma;  // minor axis
    double ratio;  // major / minor
    double angle;
};

// A frame `extent` sigmas wide around the spot (border strips at extent/2 sigma).
syn::FrameSpec frame_for(const Case& c, double snr, std::uint64_t seed, double extent = 10) {
    syn::FrameSpec f;
    const int size = std::max(96, static_cast<int>(std::ceil(extent * c.sigma * c.ratio)));
    f.width = size + 16;
    f.height = size;
    syn::SpotSpec s;
    s.x = 0.5 * f.width + 0.37;
    s.y = 0.5 * f.height - 0.21;
    s.sigma_major = c.sigma * c.ratio;
    s.sigma_minor = c.sigma;
    s.angle = c.angle;
    s.amplitude = syn::amplitude_for_snr(snr, f.background, f.read_noise);
    f.spots = {s};
    f.seed = seed;
    return f;
}

double rel(double a, double b) {
    return a / b - 1;
}

}  // namespace

namespace {

void check_snr50(const Case& c, std::initializer_list<std::uint64_t> seeds, double extent = 10) {
    {
        for (std::uint64_t seed : seeds) {
            const syn::FrameSpec f = frame_for(c, 50, seed, extent);
            const auto img = syn::quantize<std::uint16_t>(syn::render(f));
            const BeamStats st = analyze(view(img.data(), f.width, f.height));
            const syn::Truth t = syn::truth(f.spots[0]);
            CAPTURE(c.sigma, c.ratio, seed, st.reasons());
            CAPTURE(rel(st.flux, t.flux), rel(st.sigma_x, t.sigma_x), rel(st.sigma_y, t.sigma_y));
            CAPTURE(rel(st.fit_sigma_x, t.sigma_x), rel(st.fit_sigma_y, t.sigma_y), st.sigma_xy,
                    t.correlation);
            CHECK(st.valid);
            CHECK(std::fabs(st.centroid_x - t.cx) < 0.1);
            CHECK(std::fabs(st.centroid_y - t.cy) < 0.1);
            // The Gaussian fit of the projections: within 2 % over the whole range.
            CHECK(std::fabs(rel(st.fit_sigma_x, t.sigma_x)) < 0.02);
            CHECK(std::fabs(rel(st.fit_sigma_y, t.sigma_y)) < 0.02);
            // The plain sum and second moments over the ISO window carry the background noise of
            // every window pixel: below 3 px sigma that noise alone exceeds the tolerance (see
            // docs/imaging.md), so they are held to it from 3 px (flux) and 10 px (moments) up.
            if (c.sigma >= 3) CHECK(std::fabs(rel(st.flux, t.flux)) < 0.01);
            if (c.sigma >= 10) {
                CHECK(std::fabs(rel(st.sigma_x, t.sigma_x)) < 0.02);
                CHECK(std::fabs(rel(st.sigma_y, t.sigma_y)) < 0.02);
                CHECK(std::fabs(st.sigma_xy - t.correlation) < 0.02);
            }
        }
    }
}

}  // namespace

TEST_CASE(
    "At SNR 50 centroid is within 0.1 px, flux within 1 % and sigma within 2 % for spots of 1.5 to 30 px") {
    const Case cases[] = {{1.5, 1, 0},   {1.5, 1.4, 0.6}, {3, 1, 0},
                          {3, 1.6, 0.5}, {10, 1.5, 1.0},  {30, 1.3, -0.4}};
    for (const Case& c : cases) check_snr50(c, {1u, 2u});
}

TEST_CASE("At SNR 50 a 200 px beam in a 1616x1600 frame meets the same figures") {
    check_snr50({200, 1, 0}, {3u}, 8);
}

TEST_CASE("At SNR 200 the window moments of a 1.5 px spot hold 2 % and its flux 1 %") {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        const syn::FrameSpec f = frame_for({1.5, 1, 0}, 200, seed);
        const auto img = syn::quantize<std::uint16_t>(syn::render(f));
        const BeamStats st = analyze(view(img.data(), f.width, f.height));
        const syn::Truth t = syn::truth(f.spots[0]);
        CAPTURE(seed, rel(st.flux, t.flux), rel(st.sigma_x, t.sigma_x), rel(st.sigma_y, t.sigma_y));
        CHECK(std::fabs(rel(st.flux, t.flux)) < 0.01);
        CHECK(std::fabs(rel(st.sigma_x, t.sigma_x)) < 0.02);
        CHECK(std::fabs(rel(st.sigma_y, t.sigma_y)) < 0.02);
    }
}

TEST_CASE("At SNR 10 the fitted sigma is within 5 % from 4 px up") {
    const Case cases[] = {{4, 1, 0}, {4, 1.4, 0.3}, {5, 1, 0}, {5, 1.4, 0.3}, {15, 1, 0}, {30, 1.25, 0.2}};
    for (const Case& c : cases) {
        for (std::uint64_t seed : {1u, 2u, 3u}) {
            const syn::FrameSpec f = frame_for(c, 10, seed);
            const auto img = syn::quantize<std::uint16_t>(syn::render(f));
            const BeamStats st = analyze(view(img.data(), f.width, f.height));
            const syn::Truth t = syn::truth(f.spots[0]);
            CAPTURE(c.sigma, seed, st.reasons(), rel(st.fit_sigma_x, t.sigma_x),
                    rel(st.fit_sigma_y, t.sigma_y), rel(st.sigma_x, t.sigma_x), st.snr);
            CHECK(std::fabs(rel(st.fit_sigma_x, t.sigma_x)) < 0.05);
            CHECK(std::fabs(rel(st.fit_sigma_y, t.sigma_y)) < 0.05);
        }
    }
}

TEST_CASE("At SNR 10 the 2-D fit holds sigma within 5 % from 3 px up, round and elliptical") {
    // The Cramer-Rao bound for sigma at SNR 10 is ~6.2 % / sigma[px] (docs/imaging.md): 2.1 % at
    // 3 px, so 5 % is ~2.4 standard errors there; below (3.1 % at 2 px, 4.2 % at 1.5 px) no
    // estimator holds 5 % on most frames.
    const Case cases[] = {{3, 1, 0}, {3, 1.4, 0.3}, {3.5, 1, 0}, {3.5, 1.3, -0.7}};
    for (const Case& c : cases) {
        for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
            const syn::FrameSpec f = frame_for(c, 10, seed);
            const auto img = syn::quantize<std::uint16_t>(syn::render(f));
            const BeamStats st = analyze(view(img.data(), f.width, f.height));
            const syn::Truth t = syn::truth(f.spots[0]);
            CAPTURE(c.sigma, c.ratio, seed, st.reasons(), rel(st.fit_sigma_x, t.sigma_x),
                    rel(st.fit_sigma_y, t.sigma_y));
            CHECK(st.fit_2d);
            CHECK(std::fabs(rel(st.fit_sigma_x, t.sigma_x)) < 0.05);
            CHECK(std::fabs(rel(st.fit_sigma_y, t.sigma_y)) < 0.05);
            CHECK(std::fabs(st.fit_centroid_x - t.cx) < 0.25);
            CHECK(std::fabs(st.fit_centroid_y - t.cy) < 0.25);
        }
    }
}

TEST_CASE("For small spots at SNR 10 the 2-D fit's sigma scatters less than the projections' fit") {
    // Expected rms (docs/imaging.md, 100 seeds): 2-D 1.9 %, projections 2.7 % at 3 px; 3.1 % and
    // 4.0 % at 2 px. Over 20 seeds (40 values) the rms is known to ~11 %, so 0.9 x is a safe margin.
    AnalysisOptions proj_only;
    proj_only.fit_2d_max_sigma = 0;
    Analyzer two_d, projections(proj_only);
    for (double sigma : {2.0, 3.0}) {
        double ss2 = 0, ssp = 0;
        int count = 0;
        for (std::uint64_t seed = 1; seed <= 20; ++seed) {
            const syn::FrameSpec f = frame_for({sigma, 1, 0}, 10, 100 + seed);
            const auto img = syn::quantize<std::uint16_t>(syn::render(f));
            const BeamStats a = two_d.analyze(view(img.data(), f.width, f.height));
            const BeamStats b = projections.analyze(view(img.data(), f.width, f.height));
            const syn::Truth t = syn::truth(f.spots[0]);
            REQUIRE(a.fit_2d);
            REQUIRE(!b.fit_2d);
            for (double e : {rel(a.fit_sigma_x, t.sigma_x), rel(a.fit_sigma_y, t.sigma_y)}) ss2 += e * e;
            for (double e : {rel(b.fit_sigma_x, t.sigma_x), rel(b.fit_sigma_y, t.sigma_y)}) ssp += e * e;
            count += 2;
        }
        const double rms2 = std::sqrt(ss2 / count), rmsp = std::sqrt(ssp / count);
        CAPTURE(sigma, rms2, rmsp);
        CHECK(rms2 < 0.9 * rmsp);
    }
    // A large spot keeps the projections' fit.
    const syn::FrameSpec f = frame_for({10, 1, 0}, 10, 1);
    const auto img = syn::quantize<std::uint16_t>(syn::render(f));
    CHECK(!two_d.analyze(view(img.data(), f.width, f.height)).fit_2d);
}

TEST_CASE("A gradient background is removed by the border plane") {
    syn::FrameSpec f = frame_for({8, 1.25, 0.4}, 80, 7);
    f.gradient_x = 0.8;  // 150 counts across the frame, more than the noise many times over
    f.gradient_y = -0.5;
    f.background = 200;
    const auto img = syn::quantize<std::uint16_t>(syn::render(f));
    const syn::Truth t = syn::truth(f.spots[0]);
    const BeamStats st = analyze(view(img.data(), f.width, f.height));
    CAPTURE(rel(st.flux, t.flux), rel(st.sigma_x, t.sigma_x), rel(st.fit_sigma_x, t.sigma_x));
    CHECK(st.valid);
    CHECK(std::fabs(rel(st.flux, t.flux)) < 0.01);
    CHECK(std::fabs(rel(st.sigma_x, t.sigma_x)) < 0.02);
    CHECK(std::fabs(rel(st.fit_sigma_y, t.sigma_y)) < 0.02);
    CHECK(std::fabs(st.background - 200) < 2);
    AnalysisOptions flat;
    flat.background_plane = false;
    const BeamStats st_flat = analyze(view(img.data(), f.width, f.height), flat);
    CAPTURE(rel(st_flat.sigma_x, t.sigma_x));
    CHECK(std::fabs(rel(st_flat.sigma_x, t.sigma_x)) >
          0.05);  // without the plane, the ramp biases the moments
}

TEST_CASE("Percentile background serves a beam that fills the border") {
    syn::FrameSpec f = frame_for({12, 1, 0}, 80, 3);
    f.width = f.height = 96;  // the spot's wings cover the border strips
    f.spots[0].x = 48.3;
    f.spots[0].y = 47.6;
    f.spots[0].sigma_major = f.spots[0].sigma_minor = 9;
    const auto img = syn::quantize<std::uint16_t>(syn::render(f));
    const syn::Truth t = syn::truth(f.spots[0]);
    AnalysisOptions o;
    o.background = BackgroundMethod::percentile;
    o.background_percentile = 5;
    const BeamStats pct = analyze(view(img.data(), f.width, f.height), o);
    CAPTURE(pct.background, pct.noise, rel(pct.fit_sigma_x, t.sigma_x), rel(pct.flux, t.flux));
    const double noise = std::sqrt(f.background + 25);
    CHECK(std::fabs(pct.background - f.background) < 0.5 * noise);
    CHECK(std::fabs(pct.noise - noise) < 0.2 * noise);
    CHECK(std::fabs(rel(pct.fit_sigma_x, t.sigma_x)) < 0.02);
}

TEST_CASE("0.1 % hot pixels at full scale move sigma by under 1 % with rejection, far more without") {
    syn::FrameSpec f = frame_for({10, 1.25, 0.3}, 60, 11);
    f.width = f.height = 256;
    f.spots[0].x = 128.4;
    f.spots[0].y = 127.7;
    const auto clean = syn::quantize<std::uint16_t>(syn::render(f));
    for (int cluster : {1, 2}) {
        syn::FrameSpec h = f;
        h.hot_fraction = 0.001;
        h.hot_cluster = cluster;
        h.dead_rows = {40, 200};
        const auto hot = syn::quantize<std::uint16_t>(syn::render(h));
        const BeamStats ref = analyze(view(clean.data(), f.width, f.height));
        const BeamStats with = analyze(view(hot.data(), f.width, f.height));
        AnalysisOptions plain;
        plain.reject_bad_pixels = false;
        const BeamStats without = analyze(view(hot.data(), f.width, f.height), plain);
        const double moved_with =
            std::max(std::fabs(rel(with.sigma_x, ref.sigma_x)), std::fabs(rel(with.sigma_y, ref.sigma_y)));
        const double moved_fit = std::max(std::fabs(rel(with.fit_sigma_x, ref.fit_sigma_x)),
                                          std::fabs(rel(with.fit_sigma_y, ref.fit_sigma_y)));
        const double moved_plain = std::max(std::fabs(rel(without.sigma_x, ref.sigma_x)),
                                            std::fabs(rel(without.sigma_y, ref.sigma_y)));
        // Shown in the test log: how far each estimator moved.
        WARN("hot pixels (cluster " << cluster << "): sigma moved " << 100 * moved_with
                                    << " % with rejection (" << with.rejected_pixels
                                    << " pixels replaced), fit " << 100 * moved_fit << " %, plain moments "
                                    << 100 * moved_plain << " %");
        CHECK(moved_with < 0.01);
        CHECK(moved_fit < 0.01);
        CHECK(moved_plain > 0.10);
        CHECK(std::fabs(rel(with.flux, ref.flux)) < 0.01);
        CAPTURE(with.reasons(), with.saturated_pixels);
        CHECK(with.valid);
        CHECK(!with.has(Label::saturated));  // replaced hot pixels are not a saturated beam
    }
}

TEST_CASE("Every pixel type and RGB luminance give the analysis of the same frame") {
    syn::FrameSpec f = frame_for({5, 1.4, 0.5}, 60, 5);
    f.full_scale = 250;
    f.background = 20;
    f.read_noise = 2;
    f.spots[0].amplitude = 180;
    const std::vector<double> counts = syn::render(f);
    const auto u8 = syn::quantize<std::uint8_t>(counts);
    const BeamStats ref = analyze(view(u8.data(), f.width, f.height));
    REQUIRE(ref.valid);
    auto same = [&](const BeamStats& s) {
        CHECK(s.flux == Approx(ref.flux).epsilon(1e-5));
        CHECK(s.centroid_x == Approx(ref.centroid_x).epsilon(1e-6));
        CHECK(s.sigma_y == Approx(ref.sigma_y).epsilon(1e-5));
        CHECK(s.fit_sigma_x == Approx(ref.fit_sigma_x).epsilon(1e-5));
        CHECK(s.valid);
    };
    same(analyze(view(syn::quantize<std::uint16_t>(counts).data(), f.width, f.height)));
    same(analyze(view(syn::quantize<std::int16_t>(counts).data(), f.width, f.height)));
    same(analyze(view(syn::quantize<std::int32_t>(counts).data(), f.width, f.height)));
    same(analyze(view(syn::quantize<std::uint32_t>(counts).data(), f.width, f.height)));
    std::vector<float> f32(u8.begin(), u8.end());
    std::vector<double> f64(u8.begin(), u8.end());
    same(analyze(view(f32.data(), f.width, f.height)));
    same(analyze(view(f64.data(), f.width, f.height)));
    // Grey RGB: luminance equals the grey level in every colour layout.
    const std::size_t npix = u8.size();
    std::vector<std::uint8_t> rgb1(3 * npix), rgb2(3 * npix), rgb3(3 * npix);
    const std::size_t W = static_cast<std::size_t>(f.width);
    for (std::size_t i = 0; i < npix; ++i) {
        const std::size_t y = i / W, x = i % W;
        for (std::size_t c = 0; c < 3; ++c) {
            rgb1[3 * i + c] = u8[i];
            rgb2[(3 * y + c) * W + x] = u8[i];
            rgb3[c * npix + i] = u8[i];
        }
    }
    same(analyze(view(rgb1.data(), f.width, f.height, ColorMode::rgb1)));
    same(analyze(view(rgb2.data(), f.width, f.height, ColorMode::rgb2)));
    same(analyze(view(rgb3.data(), f.width, f.height, ColorMode::rgb3)));
}

TEST_CASE("A dark frame is subtracted before anything else and the ROI reports full-frame coordinates") {
    syn::FrameSpec f = frame_for({5, 1, 0}, 80, 9);
    f.width = f.height = 200;
    f.spots[0].x = 120.2;
    f.spots[0].y = 80.6;
    syn::FrameSpec d = f;
    d.spots.clear();
    d.background = 0;
    d.poisson = false;
    d.read_noise = 0;
    d.hot_fraction = 0.002;  // fixed-pattern hot pixels live in the dark frame too
    d.hot_value = 3000;
    d.seed = 99;
    const auto dark_counts = syn::render(d);
    auto light_counts = syn::render(f);
    for (std::size_t i = 0; i < light_counts.size(); ++i) light_counts[i] += dark_counts[i];
    const auto img = syn::quantize<std::uint16_t>(light_counts);
    const auto dark = syn::quantize<std::uint16_t>(dark_counts);
    AnalysisOptions o;
    o.reject_bad_pixels = false;  // the dark frame alone must remove the fixed pattern
    o.roi = Roi{60, 30, 120, 110};
    Analyzer a(o);
    a.set_dark_frame(view(dark.data(), d.width, d.height));
    const BeamStats st = a.analyze(view(img.data(), f.width, f.height));
    const syn::Truth t = syn::truth(f.spots[0]);
    CAPTURE(st.reasons(), st.centroid_x, st.centroid_y, rel(st.flux, t.flux));
    CHECK(st.valid);
    CHECK(st.roi.x0 == 60);
    CHECK(st.roi.y1 == 140);
    CHECK(std::fabs(st.centroid_x - t.cx) < 0.1);
    CHECK(std::fabs(st.centroid_y - t.cy) < 0.1);
    CHECK(std::fabs(rel(st.flux, t.flux)) < 0.01);
    CHECK(std::fabs(rel(st.fit_sigma_x, t.sigma_x)) < 0.02);
    std::vector<std::uint16_t> small(100);
    CHECK_THROWS_WITH(a.analyze(view(small.data(), 10, 10)), Catch::Contains("dark frame is 200x200"));
}
