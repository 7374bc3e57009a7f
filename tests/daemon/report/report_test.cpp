#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include "daemon/report/png.h"
#include "daemon/report/report.h"
#include "daemon/report/svg.h"
#include "tests/support/subprocess.h"

using namespace alignd::daemon;

namespace {

RunInfo two_dof_run() {
    RunInfo r;
    r.id = 7;
    r.problem = "kb <mirrors>";
    r.config_path = "/etc/alignd/kb.yaml";
    r.config_text = "beamline: KB & friends\n";
    r.config_hash = "0123456789abcdef0123456789abcdef";
    r.dofs = {"kbv_pitch", "kbv_trans"};
    r.units = {"mrad", "mm"};
    r.snapshot = {0.0, 0.0};
    r.lower = {-1, -1};
    r.upper = {1, 1};
    r.status = "converged";
    r.started = 1.7e9;
    r.ended = 1.7e9 + 60;
    return r;
}

std::vector<Sample> samples_of_a_bowl() {
    std::vector<Sample> out;
    for (int i = 0; i < 20; ++i) {
        Sample s;
        s.seq = i;
        const double a = std::sin(i * 1.3), b = std::cos(i * 0.7);
        s.setpoints = s.readbacks = {a, b};
        s.valid = i % 6 != 5;
        if (s.valid) s.fitness = -(a - 0.2) * (a - 0.2) - b * b;
        s.outputs = {{"flux", 1e4}};
        out.push_back(s);
    }
    return out;
}

}  // namespace

TEST_CASE("Axis ticks are round numbers covering the range") {
    const auto t = svg::ticks(-0.23, 0.87, 5);
    REQUIRE(t.size() >= 4);
    CHECK(t.front() >= -0.23);
    CHECK(t.back() <= 0.87);
    for (std::size_t i = 1; i < t.size(); ++i) CHECK(t[i] - t[i - 1] == Approx(t[1] - t[0]));
    CHECK(t[1] - t[0] == Approx(0.2));
    CHECK(svg::ticks(1, 1).empty());
}

TEST_CASE("A beam frame becomes a PNG with the right signature and size") {
    std::vector<double> frame(32 * 16);
    for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<double>(i % 32);
    const auto png = encode_png(frame, 32, 16);
    REQUIRE(png.size() > 40);
    CHECK(png[0] == 0x89);
    CHECK(png[1] == 'P');
    // IHDR width and height, big-endian, at bytes 16..23.
    CHECK(png[19] == 32);
    CHECK(png[23] == 16);
    CHECK(base64({'M', 'a', 'n'}) == "TWFu");
    CHECK(base64({'M', 'a'}) == "TWE=");
    CHECK_THROWS_AS(encode_png(frame, 10, 10), alignd::InvalidInput);
}

TEST_CASE("The report is self-contained HTML with every plot, the images, the config and a summary") {
    const RunInfo run = two_dof_run();
    const auto samples = samples_of_a_bowl();
    ModelView model;
    for (int d = 0; d < 2; ++d) {
        ModelView::Slice s;
        s.dof = d;
        for (int i = 0; i <= 10; ++i) {
            s.x.push_back(-1 + 0.2 * i);
            s.mean.push_back(-s.x.back() * s.x.back());
            s.sd.push_back(0.1);
        }
        model.slices.push_back(s);
    }
    model.importance = {2.0, 0.5};
    model.map_a = 0;
    model.map_b = 1;
    model.validity = {-1, 1, -1, 1, 4, 4, std::vector<double>(16, 0.8)};
    const std::vector<BeamImage> images{{"start", 4, 2, encode_png(std::vector<double>(8, 1.0), 4, 2)},
                                        {"best", 4, 2, encode_png(std::vector<double>(8, 2.0), 4, 2)}};
    const std::string html =
        render_report(run, samples, images, {{1.7e9, "Sampling", "initial samples"}}, model);

    CHECK_THAT(html, Catch::StartsWith("<!DOCTYPE html>"));
    // 1 fitness + 2 trajectories + 2 slices + 1 validity map.
    const std::regex svg_open("<svg ");
    CHECK(std::distance(std::sregex_iterator(html.begin(), html.end(), svg_open), std::sregex_iterator()) ==
          6);
    CHECK_THAT(html, Catch::Contains("best so far"));
    CHECK_THAT(html, Catch::Contains("p(valid): kbv_pitch vs kbv_trans"));
    CHECK_THAT(html, Catch::Contains("<polygon"));  // the uncertainty band
    CHECK_THAT(html, Catch::Contains("data:image/png;base64,iVBORw0KGgo"));
    CHECK_THAT(html, Catch::Contains("beamline: KB &amp; friends"));
    CHECK_THAT(html, Catch::Contains("kb &lt;mirrors&gt;"));
    CHECK_THAT(html, Catch::Contains("20 (17 valid)"));
    // Nothing is fetched: no src= or href= to the network; the only URL is the SVG namespace.
    CHECK_THAT(html, !Catch::Contains("src=\"http"));
    CHECK_THAT(html, !Catch::Contains("href="));
    CHECK_THAT(html, !Catch::Contains("<script"));
}

TEST_CASE("Without a model the report says why instead of drawing slices") {
    ModelView model;
    model.note = "too few valid samples for a model (1)";
    const std::string html = render_report(two_dof_run(), {}, {}, {}, model);
    CHECK_THAT(html, Catch::Contains("too few valid samples"));
    CHECK_THAT(html, Catch::Contains("No camera frames"));
}

TEST_CASE("The report's model peaks where the samples do and is most certain near them") {
    RunInfo run = two_dof_run();
    std::vector<Sample> samples;
    for (int i = 0; i < 25; ++i) {
        Sample s;
        s.seq = i;
        const double a = -0.9 + 0.45 * (i % 5), b = -0.9 + 0.45 * (i / 5);
        s.readbacks = {a, b};
        s.valid = true;
        s.fitness = -(a - 0.45) * (a - 0.45) - 4 * b * b;
        samples.push_back(s);
    }
    const ModelView view = model_view(run, samples);
    INFO(view.note);
    REQUIRE(view.slices.size() == 2);
    const auto& s0 = view.slices[0];
    const auto peak = std::max_element(s0.mean.begin(), s0.mean.end()) - s0.mean.begin();
    CHECK(s0.x[static_cast<std::size_t>(peak)] == Approx(0.45).margin(0.15));
    REQUIRE(view.importance.size() == 2);
    CHECK(view.importance[1] > view.importance[0]);  // b is the sharper direction
    REQUIRE(view.map_a);
    CHECK(*view.map_a == 1);
    CHECK(view.validity.values.size() == static_cast<std::size_t>(view.validity.nx * view.validity.ny));
    for (double p : view.validity.values) CHECK((p >= 0 && p <= 1));
}

TEST_CASE("alignd report rebuilds report.html beside the journal from the journal alone") {
    const auto data = alignd::test::scratch_dir("report-cmd");
    std::int64_t id = 0;
    {
        Journal j(data + "/journal.sqlite");
        RunInfo r = two_dof_run();
        id = j.begin_run(r);
        for (auto s : samples_of_a_bowl()) {
            s.run_id = id;
            j.record_sample(s);
        }
        j.end_run(id, "converged", "plateau");
    }
    alignd::test::Subprocess cmd({alignd::test::binary("daemon/alignd"), "report", "last", "--data", data},
                                 {}, data + "/out.log");
    REQUIRE(cmd.wait(std::chrono::seconds(60)) == 0);
    const std::string path = data + "/runs/" + std::to_string(id) + "/report.html";
    CHECK_THAT(cmd.log(), Catch::Contains(path));
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    CHECK_THAT(ss.str(), Catch::Contains("kbv_trans through the best point"));
    CHECK_THAT(ss.str(), Catch::Contains("plateau"));
}
