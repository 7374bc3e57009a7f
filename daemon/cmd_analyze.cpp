#include "daemon/cmd_analyze.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string_view>

#include "core/error.h"
#include "core/imaging/options.h"
#include "daemon/imageio/image_file.h"

namespace alignd::daemon {
namespace {

constexpr std::string_view kUsage =
    "usage: alignd analyze FILE [--OPTION VALUE | --OPTION=VALUE]...\n"
    "  FILE: PNG (8/16-bit grey), TIFF (8/16/32-bit, float; none or LZW), NumPy .npy\n"
    "  options are the keys of the YAML image-analysis section (docs/imaging.md), e.g.\n"
    "  --roi 0,0,640,480 --threshold noise --threshold_k 5 --on_multiple_spots warn\n"
    "  --dark_frame FILE subtracts a dark frame of the same size\n";

std::string num(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

std::string quoted(std::string_view s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20) continue;
        out += c;
    }
    return out + "\"";
}

}  // namespace

std::string beam_stats_json(const imaging::BeamStats& s) {
    std::string j = "{";
    auto field = [&](std::string_view key, const std::string& value) {
        if (j.size() > 1) j += ",";
        j += quoted(key) + ":" + value;
    };
    field("valid", s.valid ? "true" : "false");
    field("flux", num(s.flux));
    field("peak", num(s.peak));
    field("peak_x", std::to_string(s.peak_x));
    field("peak_y", std::to_string(s.peak_y));
    field("centroid_x", num(s.centroid_x));
    field("centroid_y", num(s.centroid_y));
    field("sigma_x", num(s.sigma_x));
    field("sigma_y", num(s.sigma_y));
    field("covariance_xy", num(s.covariance_xy));
    field("sigma_xy", num(s.sigma_xy));
    field("fit_sigma_x", num(s.fit_sigma_x));
    field("fit_sigma_y", num(s.fit_sigma_y));
    field("fit_centroid_x", num(s.fit_centroid_x));
    field("fit_centroid_y", num(s.fit_centroid_y));
    field("fit_ok", s.fit_ok ? "true" : "false");
    field("fit_2d", s.fit_2d ? "true" : "false");
    field("background", num(s.background));
    field("noise", num(s.noise));
    field("snr", num(s.snr));
    field("beam_pixels", std::to_string(s.beam_pixels));
    field("spots", std::to_string(s.spots));
    field("rejected_pixels", std::to_string(s.rejected_pixels));
    field("saturated_pixels", std::to_string(s.saturated_pixels));
    field("window_iterations", std::to_string(s.window_iterations));
    auto rect = [](const imaging::Rect& r) {
        return "[" + std::to_string(r.x0) + "," + std::to_string(r.y0) + "," + std::to_string(r.width()) +
               "," + std::to_string(r.height()) + "]";
    };
    field("window", rect(s.window));
    field("roi", rect(s.roi));
    std::string labels = "[";
    for (const auto& l : s.labels) {
        if (!l.fired) continue;
        if (labels.size() > 1) labels += ",";
        labels += "{\"label\":" + quoted(imaging::to_string(l.kind)) +
                  ",\"effect\":" + quoted(imaging::to_string(l.effect)) + ",\"reason\":" + quoted(l.text()) +
                  "}";
    }
    field("labels", labels + "]");
    return j + "}";
}

int cmd_analyze(const std::vector<std::string>& args) {
    std::string file, dark_file;
    imaging::AnalysisOptions options;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "-h" || a == "--help") {
            std::cout << kUsage;
            return 0;
        }
        if (a.rfind("--", 0) != 0) {
            if (!file.empty())
                throw InvalidInput("one FILE only ('" + file + "', then '" + a + "')\n" +
                                   std::string(kUsage));
            file = a;
            continue;
        }
        std::string key = a.substr(2), value;
        if (const auto eq = key.find('='); eq != std::string::npos) {
            value = key.substr(eq + 1);
            key = key.substr(0, eq);
        } else {
            if (i + 1 >= args.size()) throw InvalidInput("option --" + key + " needs a value");
            value = args[++i];
        }
        for (char& c : key)
            if (c == '-') c = '_';
        if (key == "dark_frame")
            dark_file = value;
        else
            imaging::set_option(options, key, value);
    }
    if (file.empty()) {
        std::cerr << kUsage;
        return 2;
    }
    imaging::Analyzer analyzer(options);
    imageio::ImageFile dark;
    if (!dark_file.empty()) {
        dark = imageio::read_image(dark_file);
        analyzer.set_dark_frame(dark.view());
    }
    const imageio::ImageFile image = imageio::read_image(file);
    const imaging::BeamStats stats = analyzer.analyze(image.view());
    std::string head = "{\"file\":" + quoted(file) + ",\"format\":" + quoted(image.format) +
                       ",\"type\":" + quoted(imaging::to_string(image.type)) +
                       ",\"width\":" + std::to_string(image.width) +
                       ",\"height\":" + std::to_string(image.height) + ",";
    std::cout << head << beam_stats_json(stats).substr(1) << "\n";
    return 0;
}

}  // namespace alignd::daemon
