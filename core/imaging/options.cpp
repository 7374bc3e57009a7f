#include "core/imaging/options.h"

#include <charconv>
#include <cmath>
#include <string>

#include "core/error.h"

namespace alignd::imaging {
namespace {

[[noreturn]] void bad(std::string_view key, std::string_view value, std::string_view expected) {
    throw InvalidInput("image analysis option '" + std::string(key) + "': '" + std::string(value) +
                       "' is not " + std::string(expected));
}

double to_double(std::string_view key, std::string_view v) {
    double out = 0;
    const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
    if (ec != std::errc() || ptr != v.data() + v.size() || !std::isfinite(out)) bad(key, v, "a number");
    return out;
}

int to_int(std::string_view key, std::string_view v) {
    int out = 0;
    const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
    if (ec != std::errc() || ptr != v.data() + v.size()) bad(key, v, "an integer");
    return out;
}

bool to_bool(std::string_view key, std::string_view v) {
    if (v == "true" || v == "yes" || v == "on" || v == "1") return true;
    if (v == "false" || v == "no" || v == "off" || v == "0") return false;
    bad(key, v, "a boolean (true/false)");
}

LabelEffect to_effect(std::string_view key, std::string_view v) {
    for (auto e : {LabelEffect::invalid, LabelEffect::warn, LabelEffect::ignore})
        if (v == to_string(e)) return e;
    bad(key, v, "one of invalid, warn, ignore");
}

}  // namespace

std::string_view to_string(Label l) {
    switch (l) {
        case Label::saturated:
            return "saturated";
        case Label::clipped:
            return "clipped";
        case Label::multiple_spots:
            return "multiple_spots";
        case Label::no_beam:
            return "no_beam";
        case Label::too_few_pixels:
            return "too_few_pixels";
    }
    return "?";
}

std::string_view to_string(LabelEffect e) {
    switch (e) {
        case LabelEffect::invalid:
            return "invalid";
        case LabelEffect::warn:
            return "warn";
        case LabelEffect::ignore:
            return "ignore";
    }
    return "?";
}

std::string_view to_string(BackgroundMethod m) {
    switch (m) {
        case BackgroundMethod::none:
            return "none";
        case BackgroundMethod::border:
            return "border";
        case BackgroundMethod::percentile:
            return "percentile";
    }
    return "?";
}

std::string_view to_string(ThresholdMethod m) {
    switch (m) {
        case ThresholdMethod::none:
            return "none";
        case ThresholdMethod::noise:
            return "noise";
        case ThresholdMethod::peak_fraction:
            return "peak_fraction";
    }
    return "?";
}

const std::vector<std::string_view>& option_keys() {
    static const std::vector<std::string_view> keys{"reject_bad_pixels",
                                                    "bad_pixel_k",
                                                    "bad_pixel_contrast",
                                                    "background",
                                                    "border_width",
                                                    "background_plane",
                                                    "background_percentile",
                                                    "roi",
                                                    "threshold",
                                                    "threshold_k",
                                                    "threshold_fraction",
                                                    "threshold_moments",
                                                    "window",
                                                    "window_widths",
                                                    "window_max_iterations",
                                                    "gaussian_fit",
                                                    "fit_2d_max_sigma",
                                                    "saturation_level",
                                                    "saturated_fraction",
                                                    "clip_margin",
                                                    "min_spot_pixels",
                                                    "spot_min_fraction",
                                                    "min_snr",
                                                    "min_beam_pixels",
                                                    "on_saturated",
                                                    "on_clipped",
                                                    "on_multiple_spots",
                                                    "on_no_beam",
                                                    "on_too_few_pixels"};
    return keys;
}

void set_option(AnalysisOptions& o, std::string_view key_in, std::string_view v) {
    std::string key(key_in);
    for (char& c : key)
        if (c == '-') c = '_';
    if (key == "reject_bad_pixels")
        o.reject_bad_pixels = to_bool(key, v);
    else if (key == "bad_pixel_k")
        o.bad_pixel_k = to_double(key, v);
    else if (key == "bad_pixel_contrast")
        o.bad_pixel_contrast = to_double(key, v);
    else if (key == "background") {
        if (v == "none")
            o.background = BackgroundMethod::none;
        else if (v == "border")
            o.background = BackgroundMethod::border;
        else if (v == "percentile")
            o.background = BackgroundMethod::percentile;
        else
            bad(key, v, "one of none, border, percentile");
    } else if (key == "border_width")
        o.border_width = to_int(key, v);
    else if (key == "background_plane")
        o.background_plane = to_bool(key, v);
    else if (key == "background_percentile")
        o.background_percentile = to_double(key, v);
    else if (key == "roi") {
        int vals[4];
        std::string_view rest = v;
        for (int i = 0; i < 4; ++i) {
            const auto comma = rest.find(',');
            if ((i < 3) == (comma == std::string_view::npos)) bad(key, v, "x,y,width,height");
            vals[i] = to_int(key, rest.substr(0, comma));
            rest = i < 3 ? rest.substr(comma + 1) : std::string_view{};
        }
        o.roi = Roi{vals[0], vals[1], vals[2], vals[3]};
    } else if (key == "threshold") {
        if (v == "none")
            o.threshold = ThresholdMethod::none;
        else if (v == "noise")
            o.threshold = ThresholdMethod::noise;
        else if (v == "peak_fraction")
            o.threshold = ThresholdMethod::peak_fraction;
        else
            bad(key, v, "one of none, noise, peak_fraction");
    } else if (key == "threshold_k")
        o.threshold_k = to_double(key, v);
    else if (key == "threshold_fraction")
        o.threshold_fraction = to_double(key, v);
    else if (key == "threshold_moments")
        o.threshold_moments = to_bool(key, v);
    else if (key == "window")
        o.window = to_bool(key, v);
    else if (key == "window_widths")
        o.window_widths = to_double(key, v);
    else if (key == "window_max_iterations")
        o.window_max_iterations = to_int(key, v);
    else if (key == "gaussian_fit")
        o.gaussian_fit = to_bool(key, v);
    else if (key == "fit_2d_max_sigma")
        o.fit_2d_max_sigma = to_double(key, v);
    else if (key == "saturation_level")
        o.saturation_level = to_double(key, v);
    else if (key == "saturated_fraction")
        o.saturated_fraction = to_double(key, v);
    else if (key == "clip_margin")
        o.clip_margin = to_int(key, v);
    else if (key == "min_spot_pixels")
        o.min_spot_pixels = to_int(key, v);
    else if (key == "spot_min_fraction")
        o.spot_min_fraction = to_double(key, v);
    else if (key == "min_snr")
        o.min_snr = to_double(key, v);
    else if (key == "min_beam_pixels")
        o.min_beam_pixels = to_int(key, v);
    else if (key.starts_with("on_")) {
        for (int i = 0; i < kLabelCount; ++i) {
            if (key.substr(3) == to_string(static_cast<Label>(i))) {
                o.effect[i] = to_effect(key, v);
                return;
            }
        }
        throw InvalidInput("image analysis option '" + key +
                           "': no such label (saturated, clipped, multiple_spots, no_beam, too_few_pixels)");
    } else {
        throw InvalidInput("unknown image analysis option '" + key + "' (see docs/imaging.md)");
    }
}

void validate(const AnalysisOptions& o) {
    auto fail = [](const std::string& what) { throw InvalidInput("image analysis option " + what); };
    if (!(o.bad_pixel_k > 0)) fail("bad_pixel_k must be > 0");
    if (!(o.bad_pixel_contrast >= 0)) fail("bad_pixel_contrast must be >= 0");
    if (o.border_width < 1) fail("border_width must be >= 1");
    if (!(o.background_percentile > 0 && o.background_percentile <= 50))
        fail("background_percentile must be in (0, 50]");
    if (o.roi.x < 0 || o.roi.y < 0 || o.roi.width < 0 || o.roi.height < 0)
        fail("roi must have non-negative x, y, width, height");
    if (!(o.threshold_k > 0)) fail("threshold_k must be > 0");
    if (!(o.threshold_fraction > 0 && o.threshold_fraction < 1)) fail("threshold_fraction must be in (0, 1)");
    if (!(o.window_widths >= 0.5)) fail("window_widths must be >= 0.5 (beam widths d = 4 sigma)");
    if (o.window_max_iterations < 1) fail("window_max_iterations must be >= 1");
    if (!(o.fit_2d_max_sigma >= 0 && o.fit_2d_max_sigma <= 50))
        fail("fit_2d_max_sigma must be in [0, 50] px");
    if (!(o.saturation_level >= 0)) fail("saturation_level must be >= 0");
    if (!(o.saturated_fraction >= 0 && o.saturated_fraction < 1))
        fail("saturated_fraction must be in [0, 1)");
    if (o.clip_margin < 0) fail("clip_margin must be >= 0");
    if (o.min_spot_pixels < 1) fail("min_spot_pixels must be >= 1");
    if (!(o.spot_min_fraction >= 0 && o.spot_min_fraction <= 1)) fail("spot_min_fraction must be in [0, 1]");
    if (!(o.min_snr >= 0)) fail("min_snr must be >= 0");
    if (o.min_beam_pixels < 1) fail("min_beam_pixels must be >= 1");
}

}  // namespace alignd::imaging
