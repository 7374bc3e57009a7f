#include "daemon/report/svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace alignd::daemon::svg {
namespace {

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    return buf;
}

std::string label(double v) {
    char buf[32];
    if (v != 0 && (std::fabs(v) >= 1e5 || std::fabs(v) < 1e-3))
        std::snprintf(buf, sizeof buf, "%.2g", v);
    else
        std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

// Viridis, sampled: a colour map readable in grey and by colour-blind readers.
std::string viridis(double t) {
    static const double c[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4.0;
    const int i = std::min(3, static_cast<int>(t));
    const double f = t - i;
    char buf[16];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(c[i][0] + f * (c[i + 1][0] - c[i][0])),
                  static_cast<int>(c[i][1] + f * (c[i + 1][1] - c[i][1])),
                  static_cast<int>(c[i][2] + f * (c[i + 1][2] - c[i][2])));
    return buf;
}

struct Range {
    double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
    void add(double v) {
        if (!std::isfinite(v)) return;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    void finish() {
        if (!std::isfinite(lo)) lo = 0, hi = 1;
        if (hi - lo < 1e-12 * std::max(1.0, std::fabs(lo))) {
            const double pad = std::max(1e-9, 0.05 * std::fabs(lo));
            lo -= pad;
            hi += pad;
        }
    }
};

}  // namespace

std::string escape(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '&':
                out += "&amp;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::vector<double> ticks(double lo, double hi, int target) {
    std::vector<double> out;
    if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
    const double raw = (hi - lo) / std::max(1, target);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    // Nearest of 1, 2, 5, 10 times the power of ten (the classic "nice numbers" rule).
    const double f = raw / mag;
    const double step = mag * (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0);
    for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step)
        out.push_back(std::fabs(t) < 1e-12 * step ? 0.0 : t);
    return out;
}

std::string render(const Plot& p) {
    Range xr, yr;
    for (const auto& s : p.series) {
        for (double v : s.x) xr.add(v);
        for (double v : s.y) yr.add(v);
    }
    for (const auto& b : p.bands) {
        for (double v : b.x) xr.add(v);
        for (double v : b.lower) yr.add(v);
        for (double v : b.upper) yr.add(v);
    }
    for (const auto& h : p.heatmaps) {
        xr.add(h.x0), xr.add(h.x1), yr.add(h.y0), yr.add(h.y1);
    }
    for (double v : p.vlines) xr.add(v);
    xr.finish();
    yr.finish();
    const double left = 64, right = 16, top = 28, bottom = 44;
    const double w = p.width - left - right, h = p.height - top - bottom;
    auto X = [&](double v) { return left + (v - xr.lo) / (xr.hi - xr.lo) * w; };
    auto Y = [&](double v) { return top + h - (v - yr.lo) / (yr.hi - yr.lo) * h; };

    std::ostringstream os;
    os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << p.width << "\" height=\"" << p.height
       << "\" viewBox=\"0 0 " << p.width << " " << p.height
       << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
    os << "<rect x=\"0\" y=\"0\" width=\"" << p.width << "\" height=\"" << p.height
       << "\" fill=\"white\"/>\n";
    os << "<text x=\"" << left << "\" y=\"16\" font-size=\"13\" font-weight=\"bold\">" << escape(p.title)
       << "</text>\n";
    for (const auto& hm : p.heatmaps) {
        if (hm.nx <= 0 || hm.ny <= 0) continue;
        const double cw = (hm.x1 - hm.x0) / hm.nx, ch = (hm.y1 - hm.y0) / hm.ny;
        for (int j = 0; j < hm.ny; ++j)
            for (int i = 0; i < hm.nx; ++i) {
                const double v = hm.values[static_cast<std::size_t>(j * hm.nx + i)];
                const double xa = X(hm.x0 + i * cw), xb = X(hm.x0 + (i + 1) * cw);
                const double ya = Y(hm.y0 + (j + 1) * ch), yb = Y(hm.y0 + j * ch);
                os << "<rect x=\"" << fmt(xa) << "\" y=\"" << fmt(ya) << "\" width=\"" << fmt(xb - xa + 0.3)
                   << "\" height=\"" << fmt(yb - ya + 0.3) << "\" fill=\"" << viridis(v) << "\"/>\n";
            }
    }
    // Axes and grid.
    os << "<g stroke=\"#ccc\" stroke-width=\"0.5\">\n";
    for (double t : ticks(xr.lo, xr.hi))
        os << "<line x1=\"" << fmt(X(t)) << "\" y1=\"" << top << "\" x2=\"" << fmt(X(t)) << "\" y2=\""
           << top + h << "\"/>\n";
    for (double t : ticks(yr.lo, yr.hi, 5))
        os << "<line x1=\"" << left << "\" y1=\"" << fmt(Y(t)) << "\" x2=\"" << left + w << "\" y2=\""
           << fmt(Y(t)) << "\"/>\n";
    os << "</g>\n<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << w << "\" height=\"" << h
       << "\" fill=\"none\" stroke=\"#333\"/>\n";
    for (double t : ticks(xr.lo, xr.hi))
        os << "<text x=\"" << fmt(X(t)) << "\" y=\"" << top + h + 14 << "\" text-anchor=\"middle\">"
           << label(t) << "</text>\n";
    for (double t : ticks(yr.lo, yr.hi, 5))
        os << "<text x=\"" << left - 4 << "\" y=\"" << fmt(Y(t) + 4) << "\" text-anchor=\"end\">" << label(t)
           << "</text>\n";
    os << "<text x=\"" << left + w / 2 << "\" y=\"" << p.height - 8 << "\" text-anchor=\"middle\">"
       << escape(p.xlabel) << "</text>\n";
    os << "<text transform=\"translate(14," << top + h / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
       << escape(p.ylabel) << "</text>\n";

    for (const auto& b : p.bands) {
        os << "<polygon fill=\"" << b.color << "\" fill-opacity=\"" << b.opacity
           << "\" stroke=\"none\" points=\"";
        for (std::size_t i = 0; i < b.x.size(); ++i) os << fmt(X(b.x[i])) << "," << fmt(Y(b.upper[i])) << " ";
        for (std::size_t i = b.x.size(); i-- > 0;) os << fmt(X(b.x[i])) << "," << fmt(Y(b.lower[i])) << " ";
        os << "\"/>\n";
    }
    for (double v : p.vlines)
        os << "<line x1=\"" << fmt(X(v)) << "\" y1=\"" << top << "\" x2=\"" << fmt(X(v)) << "\" y2=\""
           << top + h << "\" stroke=\"#d62728\" stroke-dasharray=\"4,3\"/>\n";
    auto draw = [&](const Series& s) {
        if (s.line && s.x.size() > 1) {
            os << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"" << s.width
               << "\" points=\"";
            for (std::size_t i = 0; i < s.x.size(); ++i)
                if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
                    os << fmt(X(s.x[i])) << "," << fmt(Y(s.y[i])) << " ";
            os << "\"/>\n";
        }
        if (s.markers)
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
                const bool hollow = i < s.hollow.size() && s.hollow[i];
                os << "<circle cx=\"" << fmt(X(s.x[i])) << "\" cy=\"" << fmt(Y(s.y[i])) << "\" r=\"2.5\" "
                   << (hollow ? "fill=\"white\" stroke=\"" + s.color + "\"" : "fill=\"" + s.color + "\"")
                   << "/>\n";
            }
    };
    for (const auto& s : p.series) draw(s);
    for (const auto& s : p.overlays) draw(s);
    // Legend.
    double ly = top + 12;
    for (const auto* group : {&p.series, &p.overlays})
        for (const auto& s : *group) {
            if (s.label.empty()) continue;
            os << "<rect x=\"" << left + w - 150 << "\" y=\"" << ly - 8
               << "\" width=\"10\" height=\"10\" fill=\"" << s.color << "\"/><text x=\"" << left + w - 136
               << "\" y=\"" << ly + 1 << "\">" << escape(s.label) << "</text>\n";
            ly += 14;
        }
    for (const auto& b : p.bands) {
        if (b.label.empty()) continue;
        os << "<rect x=\"" << left + w - 150 << "\" y=\"" << ly - 8 << "\" width=\"10\" height=\"10\" fill=\""
           << b.color << "\" fill-opacity=\"" << b.opacity << "\"/><text x=\"" << left + w - 136 << "\" y=\""
           << ly + 1 << "\">" << escape(b.label) << "</text>\n";
        ly += 14;
    }
    os << "</svg>\n";
    return os.str();
}

}  // namespace alignd::daemon::svg
