#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "daemon/cmd_ask_tell.h"
#include "tests/support/subprocess.h"

using alignd::daemon::AskTellSession;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

const char* kConfig = R"Y(dofs:
  - {name: x1, search: [-2, 2]}
  - {name: x2, search: [-2, 2]}
  - {name: hold, search: [0, 1], active: false}
objectives:
  - {name: f, from: "-(x1s + x2s)", target: max}
  - {name: x1s, from: "p1 * p1", transform: none, constraint: [0, 100]}
  - {name: x2s, from: "p2 * p2", constraint: [0, 100]}
agent:
  init: {points: 4}
  batch: 2
  stop: {max_evaluations: 10}
  seed: 5
)Y";

AskTellSession session() {
    alignd::config::LoadOptions o;
    o.mode = alignd::config::LoadOptions::Mode::ask_tell;
    return AskTellSession(alignd::config::load_text(kConfig, "t.yaml", o));
}

json call(AskTellSession& s, const json& request) {
    return json::parse(s.handle(request.dump()));
}

}  // namespace

TEST_CASE("ask-tell: ask answers points by DOF name inside the search box, tell answers ok n") {
    AskTellSession s(alignd::config::load_text(kConfig, "t.yaml", [] {
        alignd::config::LoadOptions o;
        o.mode = alignd::config::LoadOptions::Mode::ask_tell;
        return o;
    }()));
    int evaluations = 0;
    for (int round = 0; round < 4; ++round) {
        const json a = call(s, {{"ask", 2}});
        REQUIRE(a.contains("points"));
        REQUIRE(a["points"].size() == 2);
        json tell = json::array();
        for (const auto& p : a["points"]) {
            const double x1 = p["x1"], x2 = p["x2"];
            CHECK(std::abs(x1) <= 2.0);
            CHECK(std::abs(x2) <= 2.0);
            CHECK(p["hold"] == 0.5);  // inactive: held at the centre of its range
            // Raw outputs only: the objectives are computed from p1, p2 by their expressions.
            tell.push_back({{"x", {{"x1", x1}, {"x2", x2}}}, {"y", {{"p1", x1 - 0.5}, {"p2", x2 + 0.25}}}});
        }
        CHECK(call(s, {{"tell", tell}}) == json{{"ok", 2}});
        evaluations += 2;
    }
    const json st = call(s, {{"state", true}});
    CHECK(st["evaluations"] == evaluations);
    CHECK(st["batches"] == 4);
    CHECK(st["converged"] == false);
    const json b = call(s, {{"best", true}});
    REQUIRE(b["x"].is_object());
    CHECK(b["fitness"].get<double>() <= 0.0);
    CHECK(b["index"].get<int>() >= 0);
}

TEST_CASE("ask-tell: a bad line gets an error object and the session keeps serving") {
    AskTellSession s = session();
    auto error_of = [&](const std::string& line) {
        const json j = json::parse(s.handle(line));
        return j.contains("error") ? j["error"].get<std::string>() : std::string("(no error)");
    };
    CHECK_THAT(error_of("not json"), Catch::StartsWith("not a JSON line"));
    CHECK_THAT(error_of("[1, 2]"), Catch::Contains("one key: ask, tell, best or state"));
    CHECK_THAT(error_of(R"({"asks": 1})"), Catch::Contains("unknown request \"asks\""));
    CHECK_THAT(error_of(R"({"ask": -1})"), Catch::Contains("between 1 and 1000"));
    CHECK_THAT(error_of(R"({"ask": "two"})"), Catch::Contains("positive whole number"));
    CHECK_THAT(error_of(R"({"tell": [{"x": {"x1": 0}, "y": {"p1": 0, "p2": 0}}]})"),
               Catch::Contains("dof 'x2'"));
    CHECK_THAT(error_of(R"({"tell": [{"x": {"x1": 0, "x2": 0}, "y": {"p1": 0}}]})"),
               Catch::Contains("needs the output 'p2'"));
    CHECK_THAT(error_of(R"({"tell": [{"x": {"x1": 0, "x2": "a"}}]})"),
               Catch::Contains("tell[0].x.x2 must be a number"));
    CHECK_THAT(error_of(R"({"tell": [{"x": {"x1": 0, "x2": 0}, "z": 1}]})"),
               Catch::Contains("unknown key \"z\""));
    // Nothing of the above was recorded; a good line still works.
    CHECK(call(s, {{"state", true}})["evaluations"] == 0);
    CHECK(call(s, {{"tell", {{"x", {{"x1", 0}, {"x2", 0}}}, {"y", {{"p1", 0}, {"p2", 0}}}}}}) ==
          json{{"ok", 1}});
    CHECK(call(s, {{"state", true}})["evaluations"] == 1);
}

TEST_CASE("ask-tell: invalid measurements are recorded as invalid, and constraints make points invalid") {
    AskTellSession s = session();
    CHECK(call(s, {{"tell",
                    json::array({{{"x", {{"x1", 1}, {"x2", 1}}}, {"valid", false}, {"reason", "no beam"}},
                                 {{"x", {{"x1", 0}, {"x2", 0}}}, {"y", {{"p1", 20}, {"p2", 0}}}},
                                 {{"x", {{"x1", -1}, {"x2", 1}}}, {"y", {{"p1", 1}, {"p2", 1}}}}})}}) ==
          json{{"ok", 3}});
    const json b = call(s, {{"best", true}});
    CHECK(b["x"]["x1"] == -1);  // the only valid one: x1s = 400 broke its constraint [0, 100]
    CHECK(b["fitness"] == -2);
}

TEST_CASE("alignd ask-tell serves a whole conversation on stdin and stdout, one answer per line") {
    const std::string dir = alignd::test::scratch_dir("ask-tell");
    std::ofstream(dir + "/c.yaml") << kConfig;
    std::ofstream(dir + "/in.jsonl") << "{\"ask\": 2}\n\nnonsense\n{\"state\": true}\n{\"best\": true}\n";
    alignd::test::Subprocess p({"/bin/sh", "-c", "exec \"$0\" ask-tell --config \"$1\" < \"$2\" 2>/dev/null",
                                alignd::test::binary("daemon/alignd"), dir + "/c.yaml", dir + "/in.jsonl"},
                               {}, dir + "/out.jsonl");
    REQUIRE(p.wait(60s) == 0);
    std::ifstream out(dir + "/out.jsonl");
    std::vector<json> lines;
    for (std::string line; std::getline(out, line);) lines.push_back(json::parse(line));
    REQUIRE(lines.size() == 4);  // the empty line gets no answer
    CHECK(lines[0]["points"].size() == 2);
    CHECK(lines[1].contains("error"));
    CHECK(lines[2]["evaluations"] == 0);
    CHECK(lines[3]["index"] == -1);
}

TEST_CASE("alignd ask-tell refuses an invalid configuration with file:line:column and exit status 1") {
    const std::string dir = alignd::test::scratch_dir("ask-tell-bad");
    alignd::test::Subprocess p({alignd::test::binary("daemon/alignd"), "ask-tell", "--config",
                                alignd::test::source("tests/config/bad/66-ask-tell-missing-agent.yaml")},
                               {}, dir + "/out.log");
    CHECK(p.wait(30s) == 1);
    CHECK_THAT(p.log(), Catch::Contains("66-ask-tell-missing-agent.yaml:1:1: the top level has no 'agent'"));
    alignd::test::Subprocess usage({alignd::test::binary("daemon/alignd"), "ask-tell"}, {},
                                   dir + "/usage.log");
    CHECK(usage.wait(30s) == 2);
}
