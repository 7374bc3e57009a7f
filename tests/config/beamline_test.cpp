#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "config/beamline.h"
#include "tests/support/subprocess.h"

using namespace alignd::config;
namespace fs = std::filesystem;

namespace {

const char* kMinimal = R"(beamline: t
prefix: "${P}A:"
dofs:
  - {name: m1, motor: "${P}m1", search: [-1, 1], limits: [-2, 2]}
detectors:
  - {name: cam, camera: "${P}"}
objectives:
  - {name: flux, from: cam.flux, target: max}
agent: {}
)";

LoadOptions with_env(std::map<std::string, std::string> env) {
    LoadOptions o;
    o.environment = [env](const std::string& name) -> std::optional<std::string> {
        auto it = env.find(name);
        if (it == env.end()) return std::nullopt;
        return it->second;
    };
    return o;
}

std::string write(const std::string& dir, const std::string& name, const std::string& text) {
    const std::string path = dir + "/" + name;
    fs::create_directories(fs::path(path).parent_path());
    std::ofstream(path) << text;
    return path;
}

}  // namespace

TEST_CASE("Macros come from the command line first, then the environment, then the file's macros:") {
    const std::string with_default = std::string(kMinimal) + "macros: {P: \"FILE:\"}\n";
    LoadOptions o = with_env({});
    CHECK(load_text(with_default, "a.yaml", o).prefix == "FILE:A:");
    o = with_env({{"P", "ENV:"}});
    CHECK(load_text(with_default, "a.yaml", o).prefix == "ENV:A:");
    o.macros["P"] = "CMD:";
    const Beamline b = load_text(with_default, "a.yaml", o);
    CHECK(b.prefix == "CMD:A:");
    CHECK(b.dofs[0].motor == "CMD:m1");
    CHECK(b.cameras[0].pvs.array == "CMD:image1:ArrayData");
}

TEST_CASE("A macro may carry its own default, and $(NAME) is read like ${NAME}") {
    std::string text = kMinimal;
    text.replace(text.find("\"${P}A:\""), 8, "\"${Q=DEF:}A:\"");
    text.replace(text.find("\"${P}m1\""), 8, "\"$(P)m1\"");
    LoadOptions o = with_env({{"P", "X:"}});
    const Beamline b = load_text(text, "a.yaml", o);
    CHECK(b.prefix == "DEF:A:");
    CHECK(b.dofs[0].motor == "X:m1");
}

TEST_CASE("An undefined macro is an error at its own column") {
    try {
        load_text(kMinimal, "a.yaml", with_env({}));
        FAIL("loaded");
    } catch (const ConfigError& e) {
        // prefix, motor and camera each use ${P}; the motor's macro sits at line 4, column 24.
        REQUIRE(e.diagnostics().size() == 3);
        CHECK(e.diagnostics()[1].where.line == 4);
        CHECK(e.diagnostics()[1].where.column == 24);
        CHECK_THAT(e.diagnostics()[1].message,
                   Catch::StartsWith("macro 'P' is not defined; pass -m P=VALUE"));
    }
}

TEST_CASE("parse_macro_argument reads NAME=VALUE lists and rejects anything else") {
    std::map<std::string, std::string> m;
    parse_macro_argument("P=BL1:,CAM=BL1:{Cam:1}", m);
    CHECK(m == std::map<std::string, std::string>{{"CAM", "BL1:{Cam:1}"}, {"P", "BL1:"}});
    parse_macro_argument("EMPTY=", m);
    CHECK(m.at("EMPTY").empty());
    CHECK_THROWS_WITH(parse_macro_argument("P", m), Catch::Contains("NAME=VALUE"));
    CHECK_THROWS_AS(parse_macro_argument("=x", m), alignd::InvalidInput);
}

TEST_CASE("include: merges a shared file: its list items first, mappings key by key, this file wins") {
    const std::string dir = alignd::test::scratch_dir("config-include");
    write(dir, "shared/site.yaml", R"(beamline: shared name
prefix: "S:"
dofs:
  - {name: a, motor: "S:a", search: [0, 1], limits: [0, 2]}
detectors:
  - {name: cam, camera: "S:"}
agent:
  batch: 2
  seed: 7
)");
    const std::string main = write(dir, "main.yaml", R"(include: shared/site.yaml
beamline: main name
dofs:
  - {name: b, motor: "S:b", search: [0, 1], limits: [0, 2]}
objectives:
  - {name: flux, from: cam.flux, target: max}
agent:
  seed: 9
)");
    const Beamline b = load_file(main, with_env({}));
    CHECK(b.name == "main name");
    CHECK(b.prefix == "S:");
    REQUIRE(b.dofs.size() == 2);
    CHECK(b.dofs[0].name == "a");
    CHECK(b.dofs[1].name == "b");
    CHECK(b.agent.batch == 2);
    CHECK(b.agent.seed == 9);
    // Locations still point into the file each item came from.
    CHECK(b.dofs[0].where.file.find("site.yaml") != std::string::npos);
    CHECK(b.dofs[1].where.file.find("main.yaml") != std::string::npos);
    // Every file it was built from, byte for byte, the given one first.
    REQUIRE(b.sources.size() == 2);
    CHECK(b.sources[0].path == main);
    CHECK(b.sources[0].text.rfind("include: shared/site.yaml\nbeamline: main name\n", 0) == 0);
    CHECK(b.sources[1].path.find("site.yaml") != std::string::npos);
    CHECK(b.sources[1].text.rfind("beamline: shared name\nprefix: \"S:\"\n", 0) == 0);
}

TEST_CASE("Defaults: limits required by the daemon, optional for ask-tell; agent defaults are core's") {
    const char* ask_tell = R"(dofs:
  - {name: x1, search: [0, 1]}
  - {name: x2, search: [-5, 5], active: false}
objectives:
  - {name: f, target: min}
agent: {batch: 3}
)";
    LoadOptions o = with_env({});
    o.mode = LoadOptions::Mode::ask_tell;
    const Beamline b = load_text(ask_tell, "t.yaml", o);
    CHECK(b.dofs[0].limits.lo == 0);
    CHECK(b.dofs[0].limits.hi == 1);
    CHECK_FALSE(b.dofs[1].active);
    CHECK(b.objectives[0].from.text() == "f");
    CHECK(b.agent.acquisition == "logei");
    CHECK(b.agent.max_evaluations == 100);
    CHECK(b.agent.seed == 1);
    CHECK(b.agent.batch == 3);
    CHECK(b.control.write_hosts == std::vector<std::string>{"localhost"});
    CHECK_THROWS_AS(load_text(ask_tell, "t.yaml", with_env({})), ConfigError);  // the daemon needs PVs
}

TEST_CASE("assess computes expression objectives and applies min_flux and constraints") {
    const char* text = R"Y(beamline: t
prefix: "T:"
dofs:
  - {name: m1, motor: "T:m1", search: [-1, 1], limits: [-2, 2]}
detectors:
  - {name: cam, camera: "T:"}
  - {name: i0, pv: "T:I0"}
objectives:
  - {name: flux, from: cam.flux / i0, transform: log, target: max}
  - {name: sx, from: cam.sigma_x, target: min}
  - {name: sy, from: cam.sigma_y, target: min}
  - {name: aspect, from: "max(sx, sy) / min(sx, sy)", constraint: [1, 3]}
validity: {min_flux: 100}
agent: {}
)Y";
    const Beamline b = load_text(text, "t.yaml", with_env({}));
    CHECK(b.objectives[3].target.kind == Target::Kind::none);
    auto a = assess(b, {{"cam.flux", 1000.0}, {"i0", 4.0}, {"cam.sigma_x", 2.0}, {"cam.sigma_y", 5.0}});
    CHECK(a.values.at("flux") == 250);
    CHECK(a.values.at("aspect") == 2.5);
    CHECK(a.valid);
    a = assess(b, {{"cam.flux", 50.0}, {"i0", 1.0}, {"cam.sigma_x", 1.0}, {"cam.sigma_y", 5.0}});
    CHECK_FALSE(a.valid);
    CHECK_THAT(a.reason,
               Catch::Contains("below validity.min_flux") && Catch::Contains("aspect 5.000000 is outside"));
    CHECK_THROWS_WITH(assess(b, {{"cam.flux", 1.0}}), Catch::Contains("needs the output 'i0'"));
}
