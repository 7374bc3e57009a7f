// The integer pass (uint8/uint16 mono frames: integer candidate pre-filter, no float working frame,
// AVX2 kernels where the CPU has them) against its definitions: the portable kernels, the general
// float path on the same values, and a scalar 3x3 median at every pixel.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/imaging/analyzer.h"
#include "tests/core/imaging/synthetic.h"

namespace {

using namespace alignd::imaging;
namespace syn = alignd::test::imaging;

// A hostile frame: an elliptical spot near saturation, gradient, single hot pixels and 2x2 clusters
// at full scale, dead rows and a dead column, a saturated block, odd sizes (no lane multiple).
// `mild`: hot pixels only (a frame whose moments are valid).
template <class T>
std::vector<T> hostile_frame(int w, int h, std::uint64_t seed, double full_scale, bool mild = false) {
    syn::FrameSpec f;
    f.width = w;
    f.height = h;
    f.seed = seed;
    f.full_scale = full_scale;
    f.background = 0.08 * full_scale;
    f.read_noise = full_scale > 1000 ? 5 : 1.5;
    f.gradient_x = mild ? 0.00002 * full_scale : 0.0004 * full_scale;
    f.spots = {syn::SpotSpec{0.45 * w + 0.3, 0.55 * h + 0.6, 0.05 * std::min(w, h), 0.035 * std::min(w, h),
                             0.5, 0.9 * full_scale}};
    f.hot_fraction = 0.002;
    f.hot_cluster = mild ? 1 : 1 + static_cast<int>(seed % 2);
    f.hot_value = full_scale;
    if (!mild) f.dead_rows = {3, 4, h / 3, h - 1};
    std::vector<T> px = syn::quantize<T>(syn::render(f));
    if (mild) return px;
    std::mt19937_64 rng(seed);
    const int dead_col = static_cast<int>(rng() % static_cast<std::uint64_t>(w));
    for (int y = 0; y < h; ++y) px[static_cast<std::size_t>(y) * w + dead_col] = 0;
    for (int y = h / 5; y < h / 5 + 3; ++y)
        for (int x = w / 7; x < w / 7 + 4; ++x)
            px[static_cast<std::size_t>(y) * w + x] = static_cast<T>(full_scale);
    return px;
}

bool same(double a, double b) {
    return a == b || (std::isnan(a) && std::isnan(b));
}
bool close(double a, double b, double eps) {
    return (std::isnan(a) && std::isnan(b)) || a == Approx(b).epsilon(eps);
}

void same_exactly(const BeamStats& a, const BeamStats& b) {
    CHECK(same(a.flux, b.flux));
    CHECK(same(a.peak, b.peak));
    CHECK(a.peak_x == b.peak_x);
    CHECK(a.peak_y == b.peak_y);
    CHECK(same(a.centroid_x, b.centroid_x));
    CHECK(same(a.centroid_y, b.centroid_y));
    CHECK(same(a.sigma_x, b.sigma_x));
    CHECK(same(a.sigma_y, b.sigma_y));
    CHECK(same(a.covariance_xy, b.covariance_xy));
    CHECK(same(a.fit_sigma_x, b.fit_sigma_x));
    CHECK(same(a.fit_sigma_y, b.fit_sigma_y));
    CHECK(same(a.background, b.background));
    CHECK(same(a.noise, b.noise));
    CHECK(a.rejected_pixels == b.rejected_pixels);
    CHECK(a.saturated_pixels == b.saturated_pixels);
    CHECK(a.beam_pixels == b.beam_pixels);
    CHECK(a.spots == b.spots);
    CHECK(a.window_iterations == b.window_iterations);
    CHECK(a.window.x0 == b.window.x0);
    CHECK(a.window.x1 == b.window.x1);
    CHECK(a.window.y0 == b.window.y0);
    CHECK(a.window.y1 == b.window.y1);
    CHECK(a.valid == b.valid);
    CHECK(a.reasons() == b.reasons());
}

// The float path sums the same values; only the summation order may differ with the buffers'
// alignment, so sums agree to float round-off and every count exactly.
void same_to_roundoff(const BeamStats& a, const BeamStats& b) {
    CHECK(close(a.flux, b.flux, 1e-6));
    CHECK(close(a.peak, b.peak, 1e-6));
    CHECK(a.peak_x == b.peak_x);
    CHECK(a.peak_y == b.peak_y);
    CHECK(close(a.centroid_x, b.centroid_x, 1e-7));
    CHECK(close(a.centroid_y, b.centroid_y, 1e-7));
    CHECK(close(a.sigma_x, b.sigma_x, 1e-6));
    CHECK(close(a.sigma_y, b.sigma_y, 1e-6));
    CHECK(close(a.background, b.background, 1e-9));
    CHECK(close(a.noise, b.noise, 1e-9));
    CHECK(a.rejected_pixels == b.rejected_pixels);
    CHECK(a.saturated_pixels == b.saturated_pixels);
    CHECK(a.beam_pixels == b.beam_pixels);
    CHECK(a.spots == b.spots);
    CHECK(a.valid == b.valid);
}

template <class T>
void check_type(double full_scale, const AnalysisOptions& o, int w, int h, std::uint64_t seed, bool mild) {
    const std::vector<T> px = hostile_frame<T>(w, h, seed, full_scale, mild);
    Analyzer best(o), portable(o);
    portable.set_kernels(Analyzer::Kernels::portable);
    const BeamStats b = best.analyze(view(px.data(), w, h));
    const BeamStats p = portable.analyze(view(px.data(), w, h));
    same_exactly(b, p);
    // The general path: the same values as float (no integer pre-filter, full float bound, a
    // working frame), saturation at the integer type's full scale.
    AnalysisOptions of = o;
    if (of.saturation_level == 0) of.saturation_level = full_scale;
    const std::vector<float> fl(px.begin(), px.end());
    Analyzer general(of);
    same_to_roundoff(b, general.analyze(view(fl.data(), w, h)));
    INFO(b.reasons() << " sigma " << b.sigma_x << " " << b.sigma_y << " fit " << b.fit_sigma_x);
    if (mild) CHECK(std::isfinite(b.sigma_x + b.sigma_y + b.fit_sigma_x));
    CHECK(b.rejected_pixels > 0);
}

}  // namespace

TEST_CASE("The integer pass equals the portable kernels and the float path on hostile frames") {
    const int sizes[][2] = {{203, 157}, {64, 48}, {517, 331}};
    std::uint64_t seed = 11;
    for (const auto& s : sizes) {
        for (int variant = 0; variant < 4; ++variant) {
            AnalysisOptions o;
            if (variant == 1) o.roi = Roi{5, 3, s[0] - 17, s[1] - 9};
            if (variant == 2) {
                o.threshold = ThresholdMethod::peak_fraction;
                o.threshold_moments = true;
                o.background = BackgroundMethod::percentile;
                o.bad_pixel_contrast = 0.5;
            }
            INFO("size " << s[0] << "x" << s[1] << ", variant " << variant << ", seed " << seed);
            const bool mild = variant == 3;
            check_type<std::uint16_t>(65535, o, s[0], s[1], seed, mild);
            check_type<std::uint8_t>(255, o, s[0], s[1], seed + 1, mild);
            seed += 2;
        }
    }
}

TEST_CASE("The pre-filtered rejection replaces exactly the pixels a 3x3 median at every pixel replaces") {
    // Without a background (b = 0) the exact test is r = v - median9, s = |median9|:
    // replaced iff |r| > kr and (r > c s or -r > c s / 2), kr = k sigma_r, sigma_r = 0.864 noise.
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        const int w = 151 + static_cast<int>(seed) * 7, h = 97 + static_cast<int>(seed) * 5;
        const std::vector<std::uint16_t> px = hostile_frame<std::uint16_t>(w, h, seed, 65535);
        AnalysisOptions o;
        o.background = BackgroundMethod::none;
        Analyzer a(o);
        const BeamStats st = a.analyze(view(px.data(), w, h));
        const float kr = static_cast<float>(o.bad_pixel_k * (st.noise * 0.864));
        const float c = static_cast<float>(o.bad_pixel_contrast);
        auto at = [&](int x, int y) {
            x = std::clamp(x, 0, w - 1);
            y = std::clamp(y, 0, h - 1);
            return static_cast<float>(px[static_cast<std::size_t>(y) * w + x]);
        };
        int replaced = 0, near = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                float nb[9];
                int k = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) nb[k++] = at(x + dx, y + dy);
                std::nth_element(nb, nb + 4, nb + 9);
                const float med = nb[4], v = at(x, y), r = v - med, s = std::fabs(med);
                const bool hit = std::fabs(r) > kr && (r > c * s || -r > 0.5f * c * s);
                replaced += hit;
                // Pixels within round-off of the threshold would make the count ambiguous.
                near += std::fabs(std::fabs(r) - kr) < 1e-3f * kr;
            }
        INFO("seed " << seed << ", " << near << " pixels at the threshold");
        if (near == 0) CHECK(st.rejected_pixels == replaced);
        CHECK(replaced > 0);
    }
}
