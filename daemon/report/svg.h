// Plots as SVG text, drawn here so that a report needs no plotting library and no network:
// axes with round ticks, polylines, markers, shaded bands and heat maps.
#pragma once

#include <string>
#include <vector>

namespace alignd::daemon::svg {

struct Series {
    std::vector<double> x, y;
    std::string color = "#1f77b4";
    std::string label;
    bool line = true;
    bool markers = false;
    double width = 1.5;
    std::vector<bool> hollow;  // per point, when markers: hollow marker (e.g. an invalid sample)
};

// y between lower and upper along x, filled.
struct Band {
    std::vector<double> x, lower, upper;
    std::string color = "#1f77b4";
    double opacity = 0.2;
    std::string label;
};

// Values on a regular grid over [x0, x1] x [y0, y1], row-major from the bottom row, in [0, 1].
struct HeatMap {
    double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
    int nx = 0, ny = 0;
    std::vector<double> values;
};

struct Plot {
    std::string title, xlabel, ylabel;
    int width = 520, height = 300;
    std::vector<Band> bands;
    std::vector<Series> series;
    std::vector<HeatMap> heatmaps;
    std::vector<double> vlines;  // dashed vertical markers (e.g. the best point)
    // Points drawn over everything (e.g. samples on a heat map).
    std::vector<Series> overlays;
};

inline Series make_series(std::string color, std::string label, bool line, bool markers, double width = 1.5) {
    Series s;
    s.color = std::move(color);
    s.label = std::move(label);
    s.line = line;
    s.markers = markers;
    s.width = width;
    return s;
}

inline Band make_band(std::string color, double opacity, std::string label) {
    Band b;
    b.color = std::move(color);
    b.opacity = opacity;
    b.label = std::move(label);
    return b;
}

// Round tick positions covering [lo, hi] (1, 2, 5 times a power of ten), about `target` of them.
std::vector<double> ticks(double lo, double hi, int target = 6);
std::string render(const Plot& plot);
std::string escape(const std::string& text);

}  // namespace alignd::daemon::svg
