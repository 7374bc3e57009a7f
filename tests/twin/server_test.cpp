// alignd-twin over Channel Access on loopback: the served PVs behave like motor records and an
// areaDetector camera, and the fault PVs do what docs/twin.md says.
#include <signal.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <thread>

#include "core/imaging/analyzer.h"
#include "epics/client.h"
#include "tests/support/net.h"
#include "tests/support/subprocess.h"
#include "twin/variant.h"

using namespace std::chrono_literals;
namespace ep = alignd::epics;

namespace {

// alignd-twin as a child on a free port (time scale 20, a 160x120 camera), and a client context.
class Twin {
public:
    explicit Twin(const std::string& variant = "kb4", const std::string& extra = "") {
        port_ = alignd::test::free_port();
        std::vector<std::string> argv = {alignd::test::binary("twin/alignd-twin"),
                                         "--variant",
                                         variant,
                                         "--prefix",
                                         "T:",
                                         "--port",
                                         std::to_string(port_),
                                         "--time-scale",
                                         "20",
                                         "--camera",
                                         "160x120"};
        if (!extra.empty()) argv.push_back(extra);
        const std::string dir = alignd::test::scratch_dir("twin-server");
        proc_ = std::make_unique<alignd::test::Subprocess>(
            argv, std::map<std::string, std::string>{{"EPICS_CAS_BEACON_ADDR_LIST", "127.0.0.1:1"}},
            dir + "/log");
        const auto deadline = std::chrono::steady_clock::now() + 20s;
        while (proc_->log().find("alignd-twin ready") == std::string::npos) {
            if (!proc_->running() || std::chrono::steady_clock::now() > deadline)
                FAIL("alignd-twin did not start: " << proc_->log());
            std::this_thread::sleep_for(10ms);
        }
        ctx_ = std::make_unique<ep::Context>(ep::Config::from_env()
                                                 .with_addr_list("127.0.0.1:" + std::to_string(port_))
                                                 .with_auto_addr_list(false)
                                                 .with_connect_timeout(5.0)
                                                 .with_io_timeout(10.0));
    }
    // Channels stay open for the whole test: one circuit, as a real client keeps it.
    const ep::Channel& pv(const std::string& name) const {
        auto it = channels_.find(name);
        if (it == channels_.end()) it = channels_.emplace(name, ep::Channel(*ctx_, "T:" + name)).first;
        it->second.wait_connected(5.0);
        return it->second;
    }
    template <class T>
    T get(const std::string& name) const {
        return pv(name).get<T>();
    }
    alignd::test::Subprocess& process() { return *proc_; }
    std::uint16_t port() const { return port_; }

private:
    std::uint16_t port_ = 0;
    std::unique_ptr<alignd::test::Subprocess> proc_;
    std::unique_ptr<ep::Context> ctx_;
    mutable std::map<std::string, ep::Channel> channels_;
};

// Polls until pred() holds (at most 10 s); false if it never did.
template <class F>
bool eventually(F pred) {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < deadline) {
        if (pred()) return true;
        std::this_thread::sleep_for(5ms);
    }
    return pred();
}

}  // namespace

TEST_CASE("alignd-twin announces itself once serving and stops cleanly on SIGTERM and SIGINT") {
    for (int sig : {SIGTERM, SIGINT}) {
        Twin twin;
        CHECK(twin.process().log().find("alignd-twin ready: variant=kb4 prefix=T: port=" +
                                        std::to_string(twin.port())) != std::string::npos);
        CHECK(twin.get<std::string>("kbv_pitch.EGU") == "mrad");
        twin.process().signal(sig);
        CHECK(twin.process().wait(10000ms) == 0);
    }
}

TEST_CASE("alignd-twin refuses an unknown variant or option") {
    alignd::test::Subprocess bad(
        {alignd::test::binary("twin/alignd-twin"), "--variant", "atf9", "--port", "0"});
    CHECK(bad.wait(10000ms) != 0);
    alignd::test::Subprocess worse({alignd::test::binary("twin/alignd-twin"), "--frobnicate"});
    CHECK(worse.wait(10000ms) == 2);
}

TEST_CASE("Every DOF is served as a motor record with the variant's units, limits and dynamics") {
    Twin twin("tes8");
    const auto v = alignd::twin::make_variant("tes8");
    for (const auto& d : v.dofs) {
        INFO(d.name);
        CHECK(twin.get<std::string>(d.name + ".EGU") == d.egu);
        CHECK(twin.get<std::string>(d.name + ".DESC") == d.desc);
        CHECK(twin.get<double>(d.name + ".HLM") == Approx(d.limit_hi));
        CHECK(twin.get<double>(d.name + ".LLM") == Approx(d.limit_lo));
        CHECK(twin.get<double>(d.name + ".VELO") == Approx(d.velo));
        CHECK(twin.get<double>(d.name + ".ACCL") == Approx(d.accl));
        CHECK(twin.get<double>(d.name + ".MRES") == Approx(d.mres));
        CHECK(twin.get<double>(d.name + ".RDBD") == Approx(d.rdbd));
        CHECK(twin.get<double>(d.name + ".BDST") == 0.0);
        CHECK(twin.get<double>(d.name + ".RBV") == 0.0);
        CHECK(twin.get<double>(d.name + ".VAL") == 0.0);
        CHECK(twin.get<std::int16_t>(d.name + ".DMOV") == 1);
        CHECK(twin.get<std::int16_t>(d.name + ".MOVN") == 0);
        CHECK(twin.get<std::int16_t>(d.name + ".HLS") == 0);
        CHECK(twin.get<std::int16_t>(d.name + ".LLS") == 0);
        CHECK((twin.get<std::int32_t>(d.name + ".MSTA") & 2) != 0);  // done
        CHECK(twin.get<std::int16_t>(d.name + ".STOP") == 0);
    }
}

TEST_CASE("A put-callback on VAL completes when the move is done, at the target") {
    Twin twin;
    const auto& val = twin.pv("kbv_trans");
    const double t0 = twin.get<double>("twin:SimTime_RBV");
    val.put_wait(0.2, 20.0);
    CHECK(twin.get<std::int16_t>("kbv_trans.DMOV") == 1);
    CHECK(twin.get<double>("kbv_trans.RBV") == Approx(0.2).margin(1e-4));
    CHECK(twin.get<double>("kbv_trans.VAL") == Approx(0.2));
    CHECK(twin.get<double>("twin:kbv_trans:Element_RBV") == Approx(0.2 - 0.001).margin(1e-6));
    // The move took at least distance / VELO + ACCL of simulated time (0.2 / 0.5 + 0.2 + settle).
    eventually([&] { return twin.get<double>("twin:SimTime_RBV") - t0 > 0.6; });
    CHECK(twin.get<double>("twin:SimTime_RBV") - t0 > 0.6);
    // "kbv_trans" and "kbv_trans.VAL" are one PV.
    twin.pv("kbv_trans.VAL").put_wait(-0.1, 20.0);
    CHECK(twin.get<double>("kbv_trans.RBV") == Approx(-0.1).margin(1e-4));
    CHECK(twin.get<double>("twin:kbv_trans:Element_RBV") == Approx(-0.1 + 0.001).margin(1e-6));
}

TEST_CASE("A target beyond the soft limits completes at once with LVIO and nothing moves") {
    Twin twin;
    twin.pv("kbh_pitch").put_wait(5.0, 5.0);
    CHECK(twin.get<std::int16_t>("kbh_pitch.LVIO") == 1);
    CHECK(twin.get<double>("kbh_pitch.VAL") == 0.0);
    CHECK(twin.get<double>("kbh_pitch.RBV") == 0.0);
    twin.pv("kbh_pitch.HLM").put_wait(0.05, 5.0);
    twin.pv("kbh_pitch").put_wait(0.08, 5.0);
    CHECK(twin.get<double>("kbh_pitch.RBV") == 0.0);
    twin.pv("kbh_pitch").put_wait(0.05, 20.0);
    CHECK(twin.get<std::int16_t>("kbh_pitch.LVIO") == 0);
    CHECK(twin.get<double>("kbh_pitch.RBV") == Approx(0.05).margin(1e-4));
}

TEST_CASE("STOP halts a move short of its target and completes the pending put-callback") {
    Twin twin;
    twin.pv("kbv_pitch.VELO").put_wait(0.05, 5.0);  // 0.9 mrad takes 18 s simulated, ~1 s here
    const auto& val = twin.pv("kbv_pitch");
    auto done = val.put_callback(0.9);
    REQUIRE(eventually([&] { return twin.get<std::int16_t>("kbv_pitch.MOVN") == 1; }));
    REQUIRE(eventually([&] { return twin.get<double>("kbv_pitch.RBV") > 0.05; }));
    twin.pv("kbv_pitch.STOP").put_wait(std::int16_t{1}, 5.0);
    CHECK(done.wait(5.0));
    CHECK(twin.get<std::int16_t>("kbv_pitch.DMOV") == 1);
    const double where = twin.get<double>("kbv_pitch.RBV");
    CHECK(where < 0.85);
    std::this_thread::sleep_for(100ms);
    CHECK(twin.get<double>("kbv_pitch.RBV") == where);
}

TEST_CASE("A stalled motor never completes its move until STOP") {
    Twin twin;
    twin.pv("twin:kbh_trans:Stall").put_wait(std::int16_t{1}, 5.0);
    auto done = twin.pv("kbh_trans").put_callback(0.1);
    CHECK_FALSE(done.wait(0.5));
    CHECK(twin.get<std::int16_t>("kbh_trans.DMOV") == 0);
    CHECK(twin.get<double>("kbh_trans.RBV") == 0.0);
    twin.pv("kbh_trans.STOP").put_wait(std::int16_t{1}, 5.0);
    CHECK(done.wait(5.0));
    twin.pv("twin:kbh_trans:Stall").put_wait(std::int16_t{0}, 5.0);
    twin.pv("kbh_trans").put_wait(0.1, 20.0);
    CHECK(twin.get<double>("kbh_trans.RBV") == Approx(0.1).margin(1e-4));
}

TEST_CASE("A limit fault trips the switch: HLS and the MSTA plus-limit bit, and the move ends there") {
    Twin twin;
    twin.pv("twin:kbv_trans:LimitFault").put_wait(std::int16_t{1}, 5.0);
    REQUIRE(eventually([&] { return twin.get<std::int16_t>("kbv_trans.HLS") == 1; }));
    twin.pv("kbv_trans").put_wait(0.3, 20.0);
    CHECK(twin.get<std::int16_t>("kbv_trans.HLS") == 1);
    CHECK((twin.get<std::int32_t>("kbv_trans.MSTA") & 4) != 0);
    CHECK(twin.get<double>("kbv_trans.RBV") == Approx(0.0).margin(1e-3));
    twin.pv("twin:kbv_trans:LimitFault").put_wait(std::int16_t{0}, 5.0);
    twin.pv("kbv_trans").put_wait(0.3, 20.0);
    CHECK(twin.get<std::int16_t>("kbv_trans.HLS") == 0);
    CHECK(twin.get<double>("kbv_trans.RBV") == Approx(0.3).margin(1e-4));
}

TEST_CASE("Acquire with put-callback delivers a frame whose analysis matches the twin's truth") {
    Twin twin;
    CHECK(twin.get<std::int32_t>("cam1:ArraySize0_RBV") == 160);
    CHECK(twin.get<std::int32_t>("cam1:ArraySize1_RBV") == 120);
    CHECK(twin.pv("cam1:DataType_RBV").get<ep::EnumValue>().text == "UInt16");
    CHECK(twin.pv("cam1:ColorMode_RBV").get<ep::EnumValue>().text == "Mono");
    // Bring the beam near focus so that it spans a few pixels of 5 um.
    twin.pv("kbv_pitch").put_wait(0.06, 20.0);
    twin.pv("kbh_pitch").put_wait(0.06, 20.0);
    twin.pv("cam1:Acquire").put_wait(std::int16_t{1}, 10.0);
    CHECK(twin.get<std::int32_t>("cam1:ArrayCounter_RBV") == 1);
    const auto pixels = twin.pv("image1:ArrayData").get<std::vector<std::uint16_t>>();
    REQUIRE(pixels.size() == 160u * 120u);
    const auto s = alignd::imaging::analyze(alignd::imaging::view(pixels.data(), 160, 120));
    INFO(s.reasons());
    REQUIRE(s.valid);
    const double px_um = 800.0 / 160.0;
    const double sx = twin.get<double>("twin:SigmaX_RBV") / px_um,
                 sy = twin.get<double>("twin:SigmaY_RBV") / px_um;
    CHECK(s.sigma_x == Approx(std::sqrt(sx * sx + 1.0 / 12)).epsilon(0.1));
    CHECK(s.sigma_y == Approx(std::sqrt(sy * sy + 1.0 / 12)).epsilon(0.1));
    CHECK(twin.get<double>("Stats1:CentroidX_RBV") == Approx(s.centroid_x).margin(0.5));
    CHECK(twin.get<double>("Stats1:CentroidY_RBV") == Approx(s.centroid_y).margin(0.5));
    CHECK(twin.get<double>("Stats1:MaxValue_RBV") <= 65535.0);
}

TEST_CASE("Continuous mode keeps ArrayCounter_RBV advancing until Acquire goes to 0") {
    Twin twin;
    twin.pv("cam1:ImageMode").put_wait(std::int16_t{2}, 5.0);
    twin.pv("cam1:AcquireTime").put_wait(0.2, 5.0);
    auto running = twin.pv("cam1:Acquire").put_callback(std::int16_t{1});
    REQUIRE(eventually([&] { return twin.get<std::int32_t>("cam1:ArrayCounter_RBV") >= 3; }));
    CHECK_FALSE(running.done());
    // A plain put stops it: like rsrv, the server runs one put-callback per channel at a time,
    // so a second put-callback on this channel would wait for the running acquisition.
    twin.pv("cam1:Acquire").put(std::int16_t{0});
    CHECK(running.wait(5.0));
    const auto n = twin.get<std::int32_t>("cam1:ArrayCounter_RBV");
    std::this_thread::sleep_for(100ms);
    CHECK(twin.get<std::int32_t>("cam1:ArrayCounter_RBV") == n);
}

TEST_CASE("Camera faults and a beam dump arrive through the twin: PVs") {
    Twin twin;
    twin.pv("twin:CameraFault").put_wait(std::int16_t{2}, 5.0);
    twin.pv("cam1:Acquire").put_wait(std::int16_t{1}, 10.0);
    CHECK(twin.get<double>("Stats1:MaxValue_RBV") == 65535.0);
    twin.pv("twin:CameraFault").put_wait(std::int16_t{1}, 5.0);
    twin.pv("cam1:Acquire").put_wait(std::int16_t{1}, 10.0);
    CHECK(twin.get<double>("Stats1:Total_RBV") == 0.0);
    twin.pv("twin:CameraFault").put_wait(std::int16_t{0}, 5.0);
    twin.pv("twin:BeamDump").put_wait(std::int32_t{1}, 5.0);
    twin.pv("cam1:Acquire").put_wait(std::int16_t{1}, 10.0);
    auto frame = twin.pv("image1:ArrayData").get<std::vector<std::uint16_t>>();
    CHECK(alignd::imaging::analyze(alignd::imaging::view(frame.data(), 160, 120))
              .has(alignd::imaging::Label::no_beam));
    CHECK(twin.get<std::int32_t>("twin:BeamDump") == 0);
    twin.pv("cam1:Acquire").put_wait(std::int16_t{1}, 10.0);
    frame = twin.pv("image1:ArrayData").get<std::vector<std::uint16_t>>();
    CHECK_FALSE(alignd::imaging::analyze(alignd::imaging::view(frame.data(), 160, 120))
                    .has(alignd::imaging::Label::no_beam));
}

TEST_CASE("twin:Fitness_RBV follows the motors to the recorded optimum") {
    Twin twin;
    const auto v = alignd::twin::make_variant("kb4");
    const double start = twin.get<double>("twin:Fitness_RBV");
    std::vector<ep::PutCompletion> moves;
    for (std::size_t i = 0; i < v.dim(); ++i)
        moves.push_back(twin.pv(v.dofs[i].name).put_callback(v.optimum[i]));
    for (auto& m : moves) CHECK(m.wait(20.0));
    REQUIRE(eventually([&] { return twin.get<double>("twin:Fitness_RBV") > start + 1.0; }));
    CHECK(twin.get<double>("twin:Fitness_RBV") == Approx(v.optimum_fitness).margin(0.05));
}

TEST_CASE("A PV disconnected on demand drops its clients and returns on reconnect") {
    Twin twin;
    const auto& rbv = twin.pv("kbv_pitch.RBV");
    REQUIRE(rbv.connected());
    twin.pv("twin:Disconnect").put_wait(std::string("kbv_pitch.RBV"), 5.0);
    CHECK(eventually([&] { return !rbv.connected(); }));
    twin.pv("twin:Reconnect").put_wait(std::string("all"), 5.0);
    CHECK(eventually([&] { return rbv.connected(); }));
    CHECK(rbv.get<double>() == 0.0);
}
