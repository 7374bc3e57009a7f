// `alignd check` against the digital twin served over CA on a loopback port.
#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
#include <thread>

#include "tests/support/net.h"
#include "tests/support/subprocess.h"

using namespace std::chrono_literals;
using alignd::test::binary;
using alignd::test::Subprocess;

namespace {

// alignd-twin on a free port, ready when it says so.
struct Twin {
    std::uint16_t port = alignd::test::free_port();
    std::string dir = alignd::test::scratch_dir("check-twin");
    Subprocess process{
        {binary("twin/alignd-twin"), "--variant", "kb4", "--prefix", "TWIN:", "--port", std::to_string(port)},
        {},
        dir + "/twin.log"};
    Twin() {
        for (int i = 0; i < 200 && process.log().find("alignd-twin ready") == std::string::npos; ++i) {
            REQUIRE(process.running());
            std::this_thread::sleep_for(50ms);
        }
        REQUIRE_THAT(process.log(), Catch::Contains("alignd-twin ready"));
    }
    std::map<std::string, std::string> env() const {
        return {{"EPICS_CA_AUTO_ADDR_LIST", "NO"},
                {"EPICS_CA_ADDR_LIST", "127.0.0.1:" + std::to_string(port)}};
    }
};

struct Result {
    int status;
    std::string output;
};

Result check(const std::vector<std::string>& args, const std::map<std::string, std::string>& env) {
    std::vector<std::string> argv{binary("daemon/alignd"), "check"};
    argv.insert(argv.end(), args.begin(), args.end());
    Subprocess p(argv, env, alignd::test::scratch_dir("check-run") + "/out.log");
    const int status = p.wait(60s);
    return {status, p.log()};
}

}  // namespace

TEST_CASE("alignd check passes the twin-kb4 example against the twin: every PV connected, no mismatch") {
    Twin twin;
    const Result r =
        check({alignd::test::source("config/examples/twin-kb4.yaml"), "-m", "P=TWIN:"}, twin.env());
    INFO(r.output);
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("summary: 30 PVs, 30 ok, 0 failed, 0 mismatches"));
    CHECK_THAT(r.output, Catch::Contains("ok    TWIN:kbv_pitch.VAL") &&
                             Catch::Contains("double[1] mrad limits [-1, 1]"));
    CHECK_THAT(r.output, Catch::Contains("TWIN:image1:ArrayData") && Catch::Contains("short[307200]"));
    CHECK_THAT(r.output, Catch::Contains("camera cam width: long[1] = 640"));
}

TEST_CASE(
    "alignd check reports unconnected PVs, soft limits narrower than the limits and a camera smaller than "
    "the ROI") {
    Twin twin;
    const std::string file = alignd::test::scratch_dir("check-mismatch") + "/mismatch.yaml";
    std::ofstream(file) << R"(beamline: mismatches
prefix: "TWIN:ALIGN:"
dofs:
  - {name: kbv_pitch, motor: "TWIN:kbv_pitch", units: mrad, search: [-0.1, 0.1], limits: [-2, 2]}
  - {name: kbv_trans, motor: "TWIN:kbv_trans", units: um, search: [-0.1, 0.1], limits: [-1, 1]}
detectors:
  - {name: cam, camera: "TWIN:", roi: [0, 0, 1024, 1024]}
  - {name: i0, pv: "TWIN:no_such_ion_chamber"}
objectives:
  - {name: flux, from: cam.flux / i0, transform: log, target: max}
agent: {}
)";
    const Result r = check({file, "--timeout", "2"}, twin.env());
    INFO(r.output);
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Catch::Contains("FAIL  TWIN:no_such_ion_chamber") &&
                             Catch::Contains("not connected within 2 s"));
    CHECK_THAT(r.output,
               Catch::Contains("MISMATCH dof kbv_pitch: the motor's soft limits [-1, 1] are narrower than "
                               "the configured limits [-2, 2]"));
    CHECK_THAT(
        r.output,
        Catch::Contains("MISMATCH dof kbv_trans: TWIN:kbv_trans.VAL is in mm, the configuration says um"));
    CHECK_THAT(r.output,
               Catch::Contains("MISMATCH camera cam: the image is 640 x 480 pixels, smaller than the ROI "
                               "[0, 0, 1024, 1024]"));
    CHECK_THAT(r.output, Catch::Contains("summary: 19 PVs, 18 ok, 1 failed, 3 mismatches"));
}

TEST_CASE("alignd check of an invalid file lists every error with file:line:column and connects nothing") {
    const Result r = check({alignd::test::source("tests/config/bad/68-many-errors-at-once.yaml")}, {});
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Catch::Contains("68-many-errors-at-once.yaml:6:13: search [-3, 1]"));
    CHECK_THAT(r.output, Catch::Contains("68-many-errors-at-once.yaml:19:19: unknown key 'sed' in agent"));
    CHECK_THAT(r.output, Catch::Contains("7 errors; nothing was connected"));
    CHECK(r.output.find("connecting") == std::string::npos);
}

TEST_CASE("alignd check --no-connect validates only; a usage error exits 2") {
    const Result ok = check({alignd::test::source("config/examples/twin-tes8.yaml"), "--no-connect"}, {});
    CHECK(ok.status == 0);
    CHECK_THAT(ok.output,
               Catch::Contains("valid: 8 dofs (8 active), 1 camera, 0 scalar detectors, 3 objectives"));
    CHECK(check({}, {}).status == 2);
    CHECK(check({"a.yaml", "--timeout", "soon"}, {}).status == 2);
    CHECK(check({"a.yaml", "-m", "novalue"}, {}).status == 2);
}
