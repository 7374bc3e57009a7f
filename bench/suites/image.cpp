// Suite "image": the full beam-analysis pipeline (dark-free, bad-pixel rejection on, border
// background, noise threshold, ISO window, projection fits, labels) on one core, against a plain
// memory pass over the same frame measured in the same run. Target: 2048x2048 uint16 under 20 ms
// and within 10x of the memory pass.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "core/imaging/analyzer.h"

namespace alignd::bench {
namespace {

// A camera-like frame: Gaussian beam (sigma 4 % of the width), background 100 counts with
// photon-like noise, 0.1 % hot pixels at full scale (unless told otherwise).
// With spot_sigma_px > 0 the beam is that small instead (sigma_x 1.2 x sigma_y = spot_sigma_px).
template <class T>
std::vector<T> beam_frame(int w, int h, double full_scale, std::uint64_t seed, double hot_fraction = 0.001,
                          double spot_sigma_px = 0) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0, 1);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<T> img(static_cast<std::size_t>(w) * h);
    const double sx = spot_sigma_px > 0 ? 1.2 * spot_sigma_px : 0.04 * w;
    const double sy = spot_sigma_px > 0 ? spot_sigma_px : 0.03 * w;
    const double cx = 0.52 * w, cy = 0.47 * h;
    const double amp = 0.6 * full_scale - 100, bg = std::min(100.0, 0.1 * full_scale);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = (x - cx) / sx, dy = (y - cy) / sy;
            const double mean = bg + amp * std::exp(-0.5 * (dx * dx + dy * dy));
            double v = mean + std::sqrt(mean) * normal(rng);
            if (u(rng) < hot_fraction) v = full_scale;
            img[static_cast<std::size_t>(y) * w + x] = static_cast<T>(std::clamp(v, 0.0, full_scale));
        }
    return img;
}

// Median CPU time of this thread for fn(): on a shared machine wall time also counts the other
// processes' turns, so both are reported.
double median_cpu_seconds(const std::function<void()>& fn, int repeats) {
    std::vector<double> t;
    for (int i = 0; i < repeats; ++i) {
        timespec a{}, b{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
        fn();
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
        t.push_back(static_cast<double>(b.tv_sec - a.tv_sec) +
                    1e-9 * static_cast<double>(b.tv_nsec - a.tv_nsec));
    }
    std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(t.size() / 2), t.end());
    return t[t.size() / 2];
}

// spot_sigma_px > 0: a small spot (beam_frame); fit_2d_max_sigma >= 0 overrides the option (0: the
// projections' fits only), so that a pair of cases shows what the 2-D fit costs.
template <class T>
void run_case(const char* name, int w, int h, int reps, bool reject = true, double hot_fraction = 0.001,
              double spot_sigma_px = 0, double fit_2d_max_sigma = -1) {
    const double full_scale = static_cast<double>(std::numeric_limits<T>::max());
    const std::vector<T> img = beam_frame<T>(w, h, full_scale, 1, hot_fraction, spot_sigma_px);
    const imaging::ImageView v = imaging::view(img.data(), w, h);
    imaging::AnalysisOptions options;
    options.reject_bad_pixels = reject;
    if (fit_2d_max_sigma >= 0) options.fit_2d_max_sigma = fit_2d_max_sigma;
    imaging::Analyzer analyzer(options);
    imaging::BeamStats st = analyzer.analyze(v);  // warm-up: buffers sized here
    const double t_analyze = median_seconds([&] { st = analyzer.analyze(v); }, reps);
    const double cpu_analyze = median_cpu_seconds([&] { st = analyzer.analyze(v); }, reps);
    // The baseline ("memory pass"): every pixel read and summed, so it cannot be optimized away; the
    // yardstick of the target. Its speed depends on the build (0.37 to 0.65 ms for 2048x2048 uint16
    // in different builds of the same source, stable within each; the widening sum is compute
    // bound). Reported beside it: the frame read as 64-bit words into four accumulators, which runs
    // at the cache's or memory's speed (an 8 MB frame stays in this machine's cache between runs).
    std::uint64_t sink = 0;
    const auto pixel_pass = [&] { sink += std::accumulate(img.begin(), img.end(), std::uint64_t{0}); };
    const std::size_t nbytes = img.size() * sizeof(T);
    const auto* raw = reinterpret_cast<const unsigned char*>(img.data());
    const auto word_pass = [&] {
        std::uint64_t a[4] = {0, 0, 0, 0};
        std::size_t i = 0;
        for (; i + 32 <= nbytes; i += 32)
            for (int k = 0; k < 4; ++k) {
                std::uint64_t w;
                std::memcpy(&w, raw + i + 8 * k, 8);
                a[k] += w;
            }
        for (; i < nbytes; ++i) a[0] += raw[i];
        sink += a[0] + a[1] + a[2] + a[3];
    };
    const int pass_reps = std::max(reps, 5);
    const double t_pixel_pass = median_seconds(pixel_pass, pass_reps);
    const double t_word_pass = median_seconds(word_pass, pass_reps);
    const double cpu_pixel_pass = median_cpu_seconds(pixel_pass, pass_reps);
    const double cpu_word_pass = median_cpu_seconds(word_pass, pass_reps);
    const double t_pass = t_pixel_pass;
    const double cpu_pass = cpu_pixel_pass;
    const double bytes = static_cast<double>(nbytes);
    JsonLine("image", name)
        .add("width", w)
        .add("height", h)
        .add("reject_bad_pixels", reject)
        .add("hot_fraction", hot_fraction)
        .add("ms_per_frame", t_analyze * 1e3)
        .add("memory_pass_ms", t_pass * 1e3)
        .add("word_pass_ms", t_word_pass * 1e3)
        .add("cpu_word_pass_ms", cpu_word_pass * 1e3)
        .add("cpu_ratio_to_word_pass", cpu_analyze / cpu_word_pass)
        .add("memory_pass_GBps", bytes / t_pass / 1e9)
        .add("ratio_to_memory_pass", t_analyze / t_pass)
        .add("cpu_ms_per_frame", cpu_analyze * 1e3)
        .add("cpu_memory_pass_ms", cpu_pass * 1e3)
        .add("cpu_ratio", cpu_analyze / cpu_pass)
        .add("target_2048_ms", 20.0)
        .add("sigma_x", st.sigma_x)
        .add("fit_sigma_x", st.fit_sigma_x)
        .add("fit_2d", st.fit_2d)
        .add("spot_sigma_px", spot_sigma_px)
        .add("rejected_pixels", st.rejected_pixels)
        .add("valid", st.valid)
        .add("checksum_nonzero", sink != 0)
        .print();
}

}  // namespace

void bench_image(const Args& args) {
    const int reps = args.quick ? 3 : 11;
    run_case<std::uint8_t>("640x480_uint8", 640, 480, reps * 3);
    run_case<std::uint16_t>("1024x1024_uint16", 1024, 1024, reps);
    run_case<std::uint16_t>("2048x2048_uint16", 2048, 2048, reps);
    // Without the 3x3-median step: on the same frame (its hot pixels then become spots and inflate
    // the window), and on a frame without hot pixels, with and without rejection: the difference
    // of the last two is what the median step costs.
    run_case<std::uint16_t>("2048x2048_uint16_no_rejection", 2048, 2048, reps, false);
    run_case<std::uint16_t>("2048x2048_uint16_clean", 2048, 2048, reps, true, 0.0);
    run_case<std::uint16_t>("2048x2048_uint16_clean_no_rejection", 2048, 2048, reps, false, 0.0);
    run_case<std::uint16_t>("4096x4096_uint16", 4096, 4096, args.quick ? 2 : 5);
    // A 3 px spot (sigma_x 3.6 px): refitted in 2-D by default; the second case without the 2-D
    // fit, so the difference is its cost.
    run_case<std::uint16_t>("1024x1024_uint16_spot_3px", 1024, 1024, reps, true, 0.001, 3.0);
    run_case<std::uint16_t>("1024x1024_uint16_spot_3px_no_2d", 1024, 1024, reps, true, 0.001, 3.0, 0.0);
}

}  // namespace alignd::bench
