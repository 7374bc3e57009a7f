#include "daemon/report/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>

#include "daemon/report/png.h"

namespace alignd::daemon {
namespace {

constexpr const char* palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                   "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

std::string num(double v, int digits = 4) {
    if (!std::isfinite(v)) return "&ndash;";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string when(double unix) {
    if (unix <= 0) return "&ndash;";
    const std::time_t t = static_cast<std::time_t>(unix);
    char buf[40];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
    return buf;
}

// Index of the best valid sample, or -1.
int best_index(const std::vector<Sample>& samples) {
    int best = -1;
    for (std::size_t i = 0; i < samples.size(); ++i)
        if (samples[i].valid && samples[i].fitness &&
            (best < 0 || *samples[i].fitness > *samples[static_cast<std::size_t>(best)].fitness))
            best = static_cast<int>(i);
    return best;
}

std::string fitness_plot(const std::vector<Sample>& samples) {
    svg::Plot p;
    p.title = "Fitness per evaluation";
    p.xlabel = "evaluation";
    p.ylabel = "fitness";
    svg::Series each = svg::make_series("#1f77b4", "sample", false, true, 1.5);
    svg::Series best = svg::make_series("#d62728", "best so far", true, false, 2);
    double b = -std::numeric_limits<double>::infinity();
    for (const auto& s : samples) {
        if (!s.valid || !s.fitness) continue;
        each.x.push_back(s.seq);
        each.y.push_back(*s.fitness);
        b = std::max(b, *s.fitness);
        best.x.push_back(s.seq);
        best.y.push_back(b);
    }
    p.series = {each, best};
    return svg::render(p);
}

std::string trajectory_plot(const RunInfo& run, const std::vector<Sample>& samples, std::size_t d, int best) {
    svg::Plot p;
    p.width = 360;
    p.height = 220;
    p.title = run.dofs[d];
    p.xlabel = "evaluation";
    p.ylabel = run.units[d].empty() ? run.dofs[d] : run.units[d];
    svg::Series rbv = svg::make_series(palette[d % 8], "readback", true, true, 1);
    for (const auto& s : samples) {
        if (d >= s.readbacks.size()) continue;
        rbv.x.push_back(s.seq);
        rbv.y.push_back(s.readbacks[d]);
        rbv.hollow.push_back(!s.valid);
    }
    p.series = {rbv};
    if (best >= 0) p.vlines = {static_cast<double>(samples[static_cast<std::size_t>(best)].seq)};
    return svg::render(p);
}

std::string slice_plot(const RunInfo& run, const ModelView::Slice& s, const std::vector<Sample>& samples,
                       int best) {
    svg::Plot p;
    p.width = 360;
    p.height = 220;
    const auto d = static_cast<std::size_t>(s.dof);
    p.title = run.dofs[d] + " through the best point";
    p.xlabel = run.dofs[d] + (run.units[d].empty() ? "" : " (" + run.units[d] + ")");
    p.ylabel = "modelled fitness";
    svg::Band band = svg::make_band(palette[d % 8], 0.2, "mean \xC2\xB1 2 sd");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
        band.x.push_back(s.x[i]);
        band.lower.push_back(s.mean[i] - 2 * s.sd[i]);
        band.upper.push_back(s.mean[i] + 2 * s.sd[i]);
    }
    p.bands = {band};
    svg::Series mean = svg::make_series(palette[d % 8], "posterior mean", true, false, 2);
    mean.x = s.x;
    mean.y = s.mean;
    p.series = {mean};
    if (best >= 0 && d < samples[static_cast<std::size_t>(best)].readbacks.size())
        p.vlines = {samples[static_cast<std::size_t>(best)].readbacks[d]};
    return svg::render(p);
}

std::string validity_plot(const RunInfo& run, const ModelView& m, const std::vector<Sample>& samples) {
    const auto a = static_cast<std::size_t>(*m.map_a), b = static_cast<std::size_t>(*m.map_b);
    svg::Plot p;
    p.width = 420;
    p.height = 360;
    p.title = "p(valid): " + run.dofs[a] + " vs " + run.dofs[b];
    p.xlabel = run.dofs[a];
    p.ylabel = run.dofs[b];
    p.heatmaps = {m.validity};
    svg::Series valid = svg::make_series("#ffffff", "valid sample", false, true, 1.5);
    svg::Series invalid = svg::make_series("#d62728", "invalid sample", false, true, 1.5);
    for (const auto& s : samples) {
        if (std::max(a, b) >= s.readbacks.size()) continue;
        auto& dst = s.valid ? valid : invalid;
        dst.x.push_back(s.readbacks[a]);
        dst.y.push_back(s.readbacks[b]);
    }
    p.overlays = {valid, invalid};
    return svg::render(p);
}

std::string html_escape(const std::string& s) {
    return svg::escape(s);
}

}  // namespace

std::string render_report(const RunInfo& run, const std::vector<Sample>& samples,
                          const std::vector<BeamImage>& images, const std::vector<Event>& events,
                          const ModelView& model) {
    const int best = best_index(samples);
    int valid = 0;
    for (const auto& s : samples) valid += s.valid ? 1 : 0;
    const Sample* first_valid = nullptr;
    for (const auto& s : samples)
        if (s.valid && s.fitness) {
            first_valid = &s;
            break;
        }

    std::ostringstream os;
    os << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>alignd run " << run.id
       << ": " << html_escape(run.problem) << "</title>\n<style>\n"
       << "body{font-family:sans-serif;margin:2em;max-width:1200px;color:#222}\n"
       << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px "
          "8px;text-align:left}\n"
       << "th{background:#f3f3f3}.grid{display:flex;flex-wrap:wrap;gap:8px}pre{background:#f7f7f7;padding:"
          "1em;"
          "overflow:auto}\nimg.beam{image-rendering:pixelated;width:320px;border:1px solid "
          "#999}\n</style></head><body>\n";
    os << "<h1>alignd run " << run.id << ": " << html_escape(run.problem) << "</h1>\n";

    os << "<h2>Summary</h2>\n<table>\n";
    auto row = [&](const std::string& k, const std::string& v) {
        os << "<tr><th>" << k << "</th><td>" << v << "</td></tr>\n";
    };
    row("status", html_escape(run.status) + (run.message.empty() ? "" : ": " + html_escape(run.message)));
    row("started", when(run.started));
    row("ended", when(run.ended));
    if (run.ended > run.started) row("duration", num(run.ended - run.started, 4) + " s");
    row("evaluations", std::to_string(samples.size()) + " (" + std::to_string(valid) + " valid)");
    row("fitness at the first valid sample", first_valid ? num(*first_valid->fitness, 6) : "&ndash;");
    row("best fitness", best >= 0
                            ? num(*samples[static_cast<std::size_t>(best)].fitness, 6) + " (evaluation " +
                                  std::to_string(samples[static_cast<std::size_t>(best)].seq) + ")"
                            : "&ndash;");
    row("config", html_escape(run.config_path) + " (SHA-256 " + run.config_hash.substr(0, 16) + "&hellip;)");
    os << "</table>\n<table><tr><th>DOF</th><th>units</th><th>search</th><th>start "
          "(snapshot)</th><th>best</th>"
          "<th>change</th>";
    if (!model.importance.empty()) os << "<th>importance (1/lengthscale)</th>";
    os << "</tr>\n";
    for (std::size_t d = 0; d < run.dofs.size(); ++d) {
        const double b = best >= 0 && d < samples[static_cast<std::size_t>(best)].readbacks.size()
                             ? samples[static_cast<std::size_t>(best)].readbacks[d]
                             : std::nan("");
        os << "<tr><td>" << html_escape(run.dofs[d]) << "</td><td>" << html_escape(run.units[d])
           << "</td><td>[" << num(run.lower[d]) << ", " << num(run.upper[d]) << "]</td><td>"
           << num(run.snapshot[d], 6) << "</td><td>" << num(b, 6) << "</td><td>"
           << num(b - run.snapshot[d], 4) << "</td>";
        if (d < model.importance.size()) os << "<td>" << num(model.importance[d], 3) << "</td>";
        os << "</tr>\n";
    }
    os << "</table>\n";

    os << "<h2>Fitness</h2>\n" << fitness_plot(samples);
    os << "<h2>DOF trajectories</h2>\n<p>Readbacks after verified arrival; hollow markers are invalid "
          "samples, the "
          "dashed line the best evaluation.</p>\n<div class=\"grid\">\n";
    for (std::size_t d = 0; d < run.dofs.size(); ++d) os << trajectory_plot(run, samples, d, best);
    os << "</div>\n<h2>Model</h2>\n";
    if (!model.note.empty()) os << "<p>" << html_escape(model.note) << "</p>\n";
    if (!model.slices.empty()) {
        os << "<p>Posterior of the fitness along each DOF, the others held at the best point.</p>\n<div "
              "class=\"grid\">\n";
        for (const auto& s : model.slices) os << slice_plot(run, s, samples, best);
        os << "</div>\n";
    }
    if (model.map_a && model.map_b) {
        os << "<h3>Validity map</h3>\n<p>Probability that a sample is valid on the two most important DOFs "
              "(viridis: dark = 0, yellow = 1).</p>\n"
           << validity_plot(run, model, samples);
    }

    os << "<h2>Beam images</h2>\n<div class=\"grid\">\n";
    if (images.empty()) os << "<p>No camera frames were kept for this run.</p>\n";
    for (const auto& img : images)
        os << "<figure><img class=\"beam\" alt=\"" << html_escape(img.label)
           << "\" src=\"data:image/png;base64," << base64(img.png) << "\"><figcaption>"
           << html_escape(img.label) << " (" << img.width << " x " << img.height
           << ")</figcaption></figure>\n";
    os << "</div>\n";

    os << "<h2>Events</h2>\n<table><tr><th>time</th><th>state</th><th>message</th></tr>\n";
    for (const auto& e : events)
        os << "<tr><td>" << when(e.t) << "</td><td>" << html_escape(e.state) << "</td><td>"
           << html_escape(e.message) << "</td></tr>\n";
    os << "</table>\n<h2>Configuration</h2>\n";
    if (run.config_files.size() <= 1) {
        os << "<pre>" << html_escape(run.config_text) << "</pre>\n";
    } else {
        // The top-level file, then every include: it was built from.
        for (const auto& f : run.config_files)
            os << "<h3>" << html_escape(f.path) << "</h3>\n<pre>" << html_escape(f.text) << "</pre>\n";
    }
    os << "</body></html>\n";
    return os.str();
}

}  // namespace alignd::daemon
