// `alignd analyze` reads each supported format and agrees with the in-memory analysis.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <string>

#include "core/imaging/analyzer.h"
#include "daemon/imageio/image_file.h"
#include "tests/core/imaging/synthetic.h"
#include "tests/support/subprocess.h"

using namespace std::chrono_literals;
using namespace alignd::imaging;
namespace io = alignd::daemon::imageio;
namespace syn = alignd::test::imaging;

namespace {

// The number after "key": in the command's one-line JSON (NaN prints as null).
double json_number(const std::string& json, const std::string& key) {
    const std::string tag = "\"" + key + "\":";
    const auto at = json.find(tag);
    if (at == std::string::npos) FAIL("no key " << key << " in " << json);
    const std::string value =
        json.substr(at + tag.size(), json.find_first_of(",}", at + tag.size()) - at - tag.size());
    return value == "null" ? std::nan("") : std::stod(value);
}

std::string run_analyze(const std::vector<std::string>& args, int expect_status = 0) {
    std::vector<std::string> argv{alignd::test::binary("daemon/alignd"), "analyze"};
    argv.insert(argv.end(), args.begin(), args.end());
    alignd::test::Subprocess p(argv, {}, alignd::test::scratch_dir("analyze_run") + "/out.log");
    CHECK(p.wait(60s) == expect_status);
    return p.log();
}

void agree(const std::string& json, const BeamStats& s) {
    CAPTURE(json);
    for (auto [key, value] : {std::pair{"flux", s.flux},
                              {"peak", s.peak},
                              {"centroid_x", s.centroid_x},
                              {"centroid_y", s.centroid_y},
                              {"sigma_x", s.sigma_x},
                              {"sigma_y", s.sigma_y},
                              {"sigma_xy", s.sigma_xy},
                              {"fit_sigma_x", s.fit_sigma_x},
                              {"fit_sigma_y", s.fit_sigma_y},
                              {"background", s.background},
                              {"noise", s.noise},
                              {"snr", s.snr}}) {
        CAPTURE(key);
        CHECK(json_number(json, key) == Approx(value).epsilon(1e-8));
    }
    CHECK_THAT(json, Catch::Contains(std::string("\"valid\":") + (s.valid ? "true" : "false")));
    CHECK_THAT(json, Catch::Contains(std::string("\"fit_2d\":") + (s.fit_2d ? "true" : "false")));
}

}  // namespace

TEST_CASE("alignd analyze reads PNG, TIFF and npy frames and prints the in-memory analysis as JSON") {
    const std::string dir = alignd::test::scratch_dir("analyze");
    syn::FrameSpec f;
    f.width = 160;
    f.height = 120;
    f.spots = {syn::SpotSpec{83.4, 57.2, 9, 6, 0.5, 3000}};
    f.hot_fraction = 0.001;
    const auto counts = syn::render(f);
    const auto u16 = syn::quantize<std::uint16_t>(counts);
    std::vector<double> small(counts);
    for (double& v : small) v = std::min(255.0, v / 16);
    const auto u8 = syn::quantize<std::uint8_t>(small);
    const auto u32 = syn::quantize<std::uint32_t>(counts);
    const std::vector<float> f32(counts.begin(), counts.end());

    struct Case {
        std::string file;
        ImageView view;
        std::string format;
    };
    io::write_png(dir + "/a8.png", view(u8.data(), f.width, f.height));
    io::write_png(dir + "/a16.png", view(u16.data(), f.width, f.height));
    io::write_tiff(dir + "/a8.tif", view(u8.data(), f.width, f.height));
    io::write_tiff(dir + "/a16_lzw.tif", view(u16.data(), f.width, f.height), io::TiffCompression::lzw);
    io::write_tiff(dir + "/a32.tif", view(u32.data(), f.width, f.height));
    io::write_tiff(dir + "/af_lzw.tif", view(f32.data(), f.width, f.height), io::TiffCompression::lzw);
    io::write_npy(dir + "/a16.npy", view(u16.data(), f.width, f.height));
    io::write_npy(dir + "/af.npy", view(f32.data(), f.width, f.height));
    const std::vector<Case> cases{{"a8.png", view(u8.data(), f.width, f.height), "png"},
                                  {"a16.png", view(u16.data(), f.width, f.height), "png"},
                                  {"a8.tif", view(u8.data(), f.width, f.height), "tiff"},
                                  {"a16_lzw.tif", view(u16.data(), f.width, f.height), "tiff"},
                                  {"a32.tif", view(u32.data(), f.width, f.height), "tiff"},
                                  {"af_lzw.tif", view(f32.data(), f.width, f.height), "tiff"},
                                  {"a16.npy", view(u16.data(), f.width, f.height), "npy"},
                                  {"af.npy", view(f32.data(), f.width, f.height), "npy"}};
    for (const Case& c : cases) {
        CAPTURE(c.file);
        const std::string json = run_analyze({dir + "/" + c.file});
        CHECK_THAT(json, Catch::Contains("\"format\":\"" + c.format + "\""));
        const BeamStats s = analyze(c.view);
        CHECK(s.valid);
        agree(json, s);
    }
}

TEST_CASE("alignd analyze takes the YAML option names and a dark frame, and names a bad option") {
    const std::string dir = alignd::test::scratch_dir("analyze_opts");
    syn::FrameSpec f;
    f.width = 160;
    f.height = 120;
    f.spots = {syn::SpotSpec{60.4, 57.2, 6, 6, 0, 3000}, syn::SpotSpec{120, 40, 5, 5, 0, 1200}};
    const auto u16 = syn::quantize<std::uint16_t>(syn::render(f));
    std::vector<std::uint16_t> dark(u16.size(), 7);
    io::write_tiff(dir + "/two.tif", view(u16.data(), f.width, f.height));
    io::write_tiff(dir + "/dark.tif", view(dark.data(), f.width, f.height));

    const std::string plain = run_analyze({dir + "/two.tif"});
    CHECK_THAT(plain, Catch::Contains("\"label\":\"multiple_spots\",\"effect\":\"invalid\""));
    CHECK_THAT(plain, Catch::Contains("\"valid\":false"));

    AnalysisOptions o;
    o.on(Label::multiple_spots) = LabelEffect::warn;
    o.threshold_k = 6;
    Analyzer a(o);
    a.set_dark_frame(view(dark.data(), f.width, f.height));
    const BeamStats s = a.analyze(view(u16.data(), f.width, f.height));
    const std::string json = run_analyze({dir + "/two.tif", "--on_multiple_spots", "warn", "--threshold-k=6",
                                          "--dark_frame", dir + "/dark.tif"});
    CHECK_THAT(json, Catch::Contains("\"effect\":\"warn\""));
    agree(json, s);

    const std::string bad = run_analyze({dir + "/two.tif", "--threshold_kk", "3"}, 1);
    CHECK_THAT(bad, Catch::Contains("unknown image analysis option 'threshold_kk'"));
}
