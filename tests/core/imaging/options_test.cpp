#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <new>

#include "core/error.h"
#include "core/imaging/analyzer.h"
#include "tests/core/imaging/synthetic.h"

using namespace alignd::imaging;

TEST_CASE("set_option maps every documented key and rejects unknown keys and bad values by name") {
    AnalysisOptions o;
    set_option(o, "bad_pixel_k", "4.5");
    set_option(o, "background", "percentile");
    set_option(o, "roi", "10,20,300,200");
    set_option(o, "threshold", "peak_fraction");
    set_option(o, "window-widths", "2");
    set_option(o, "reject_bad_pixels", "off");
    set_option(o, "on_multiple_spots", "warn");
    CHECK(o.bad_pixel_k == 4.5);
    CHECK(o.background == BackgroundMethod::percentile);
    CHECK((o.roi.x == 10 && o.roi.y == 20 && o.roi.width == 300 && o.roi.height == 200));
    CHECK(o.threshold == ThresholdMethod::peak_fraction);
    CHECK(o.window_widths == 2);
    CHECK(!o.reject_bad_pixels);
    CHECK(o.on(Label::multiple_spots) == LabelEffect::warn);
    CHECK_THROWS_WITH(set_option(o, "bad_pixel_kk", "1"),
                      Catch::Contains("unknown image analysis option 'bad_pixel_kk'"));
    CHECK_THROWS_WITH(set_option(o, "min_snr", "high"), Catch::Contains("'min_snr': 'high' is not a number"));
    CHECK_THROWS_WITH(set_option(o, "roi", "1,2,3"), Catch::Contains("x,y,width,height"));
    CHECK_THROWS_AS(set_option(o, "on_blurry", "warn"), alignd::InvalidInput);
    for (auto key : option_keys()) {
        AnalysisOptions fresh;
        // Every key accepts some value (it is documented and mapped).
        const bool ok = [&] {
            for (const char* v : {"1", "0.5", "true", "border", "noise", "warn", "0,0,0,0"}) {
                try {
                    set_option(fresh, key, v);
                    return true;
                } catch (const alignd::InvalidInput&) {
                }
            }
            return false;
        }();
        CAPTURE(key);
        CHECK(ok);
    }
    set_option(o, "fit_2d_max_sigma", "0");
    CHECK(o.fit_2d_max_sigma == 0);
    AnalysisOptions big;
    big.fit_2d_max_sigma = 80;
    CHECK_THROWS_WITH(validate(big), Catch::Contains("fit_2d_max_sigma"));
    AnalysisOptions bad;
    bad.background_percentile = 70;
    CHECK_THROWS_WITH(validate(bad), Catch::Contains("background_percentile"));
    CHECK_THROWS_AS(Analyzer(bad), alignd::InvalidInput);
}

TEST_CASE("analyze rejects an empty view and an ROI outside the frame") {
    std::vector<std::uint16_t> px(64 * 64, 100);
    CHECK_THROWS_AS(analyze(ImageView{}), alignd::InvalidInput);
    AnalysisOptions o;
    o.roi = Roi{60, 0, 10, 10};
    CHECK_THROWS_WITH(analyze(view(px.data(), 64, 64), o), Catch::Contains("outside the 64x64 frame"));
}

// Counting allocator: the Analyzer must not allocate per frame once warmed up. AddressSanitizer
// owns operator new itself (a replacement here makes it report every Catch2 delete as a
// mismatch), so the check runs in the plain build only.
#if !defined(__SANITIZE_ADDRESS__)
namespace {
thread_local long g_allocations = 0;
}
void* operator new(std::size_t n) {
    ++g_allocations;
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}

TEST_CASE("An Analyzer allocates nothing per frame after the first frame") {
    namespace syn = alignd::test::imaging;
    syn::FrameSpec f;
    f.width = 300;
    f.height = 220;
    f.spots = {syn::SpotSpec{150.2, 110.7, 12, 8, 0.3, 3000}};
    f.hot_fraction = 0.001;
    std::vector<std::vector<std::uint16_t>> frames;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        f.seed = seed;
        f.spots[0].x += 3;
        frames.push_back(syn::quantize<std::uint16_t>(syn::render(f)));
    }
    Analyzer a;
    a.analyze(view(frames[0].data(), f.width, f.height));
    const long before = g_allocations;
    double flux = 0;
    for (const auto& fr : frames) flux += a.analyze(view(fr.data(), f.width, f.height)).flux;
    CHECK(g_allocations - before == 0);
    CHECK(flux > 0);
}

TEST_CASE("An Analyzer allocates nothing per frame after the first when small spots are fitted in 2-D") {
    namespace syn = alignd::test::imaging;
    syn::FrameSpec f;
    f.width = 200;
    f.height = 160;
    f.hot_fraction = 0.001;
    std::vector<std::vector<std::uint16_t>> frames;
    // The first frame's spot is the smallest: later ones need larger 2-D windows.
    for (double sigma : {1.5, 3.0, 5.5, 2.0}) {
        f.spots = {syn::SpotSpec{100.3, 80.6, sigma, sigma, 0, 2000}};
        f.seed = static_cast<std::uint64_t>(10 * sigma);
        frames.push_back(syn::quantize<std::uint16_t>(syn::render(f)));
    }
    Analyzer a;
    CHECK(a.analyze(view(frames[0].data(), f.width, f.height)).fit_2d);
    const long before = g_allocations;
    int fitted = 0;
    for (const auto& fr : frames) fitted += a.analyze(view(fr.data(), f.width, f.height)).fit_2d;
    CHECK(g_allocations - before == 0);
    CHECK(fitted == 4);
}
#endif  // !__SANITIZE_ADDRESS__
