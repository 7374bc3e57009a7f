// Devices against alignd-twin (a child process on a free loopback port): the motor records and
// the areaDetector camera of a simulated KB beamline, with its fault PVs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <thread>

#include "core/imaging/analyzer.h"
#include "epics/camera.h"
#include "epics/motor.h"
#include "epics/scalar_detector.h"
#include "tests/support/net.h"
#include "tests/support/subprocess.h"

using namespace alignd::epics;
using namespace std::chrono_literals;

namespace {

class Twin {
public:
    explicit Twin(double time_scale) : port_(alignd::test::free_port()) {
        const std::string dir = alignd::test::scratch_dir("devices-twin");
        proc_ = std::make_unique<alignd::test::Subprocess>(
            std::vector<std::string>{alignd::test::binary("twin/alignd-twin"), "--variant", "kb4", "--prefix",
                                     "DT:", "--port", std::to_string(port_), "--time-scale",
                                     std::to_string(time_scale), "--camera", "160x120"},
            std::map<std::string, std::string>{{"EPICS_CAS_BEACON_ADDR_LIST", "127.0.0.1:1"}}, dir + "/log");
        const auto deadline = std::chrono::steady_clock::now() + 20s;
        while (proc_->log().find("alignd-twin ready") == std::string::npos) {
            if (!proc_->running() || std::chrono::steady_clock::now() > deadline)
                FAIL("alignd-twin did not start: " << proc_->log());
            std::this_thread::sleep_for(10ms);
        }
        ctx_ = std::make_unique<Context>(Config::from_env()
                                             .with_addr_list("127.0.0.1:" + std::to_string(port_))
                                             .with_auto_addr_list(false)
                                             .with_io_timeout(10));
    }
    const Context& ctx() const { return *ctx_; }
    // A channel kept open for the whole test.
    const Channel& pv(const std::string& name) {
        auto it = channels_.find(name);
        if (it == channels_.end()) it = channels_.emplace(name, Channel(*ctx_, "DT:" + name)).first;
        it->second.wait_connected(5.0);
        return it->second;
    }
    MotorConfig motor(const std::string& dof, double backlash = 0) const {
        MotorConfig c;
        c.dof = dof;
        c.record = "DT:" + dof;
        c.limit_low = -0.9;
        c.limit_high = 0.9;
        c.backlash = backlash;
        c.timeout_margin = 2;
        return c;
    }

private:
    std::uint16_t port_;
    std::unique_ptr<alignd::test::Subprocess> proc_;
    std::unique_ptr<Context> ctx_;
    std::map<std::string, Channel> channels_;
};

}  // namespace

TEST_CASE("Twin: a motor record's fields are read at connect and moves arrive within RDBD") {
    Twin twin(20);
    Motor m(twin.ctx(), twin.motor("kbv_pitch"));
    CHECK(m.info().is_record);
    CHECK(m.info().velocity == Approx(0.5));
    CHECK(m.info().retry_deadband == Approx(2e-4));
    CHECK(m.info().resolution == Approx(1e-4));
    CHECK(m.info().high_limit == Approx(1));
    CHECK(m.info().low_limit == Approx(-1));
    CHECK(m.info().units == "mrad");
    const MoveResult r = m.move_to(0.05);
    CHECK(r.readback == Approx(0.05).margin(2e-4));
    CHECK(r.approach == Direction::Positive);
    CHECK(m.move_to(-0.03).approach == Direction::Negative);
    CHECK(twin.pv("kbv_pitch.DMOV").get<std::int16_t>() == 1);
}

TEST_CASE("Twin: without backlash the element's position depends on the approach, with it it repeats") {
    Twin twin(20);
    Motor plain(twin.ctx(), twin.motor("kbv_trans"));
    Motor corrected(twin.ctx(), twin.motor("kbh_trans", 0.02));
    const Channel& ev = twin.pv("twin:kbv_trans:Element_RBV");
    const Channel& eh = twin.pv("twin:kbh_trans:Element_RBV");

    plain.move_to(-0.05);
    plain.move_to(0.04);
    const double from_below = ev.get<double>();
    plain.move_to(0.1);
    plain.move_to(0.04);
    const double from_above = ev.get<double>();
    CHECK(std::abs(from_above - from_below) == Approx(0.002).margin(2e-4));  // the play

    corrected.move_to(-0.05);
    corrected.move_to(0.04);
    const double b_below = eh.get<double>();
    corrected.move_to(0.1);
    const MoveResult r = corrected.move_to(0.04);
    CHECK(r.overshoot);
    CHECK(r.approach == Direction::Positive);
    CHECK(eh.get<double>() == Approx(b_below).margin(1e-4));
}

TEST_CASE("Twin: a stalled motor times out with a clear error and is stopped") {
    Twin twin(20);
    MotorConfig c = twin.motor("kbh_pitch");
    c.timeout_factor = 1;
    c.timeout_margin = 0.5;
    Motor m(twin.ctx(), c);
    twin.pv("twin:kbh_pitch:Stall").put_wait(std::int16_t{1});
    try {
        m.move_to(0.3);
        FAIL("a stalled move succeeded");
    } catch (const MotorError& e) {
        CHECK(e.dof() == "kbh_pitch");
        CHECK_THAT(e.what(), Catch::Contains("did not complete") && Catch::Contains("DT:kbh_pitch.VAL"));
    }
    twin.pv("twin:kbh_pitch:Stall").put_wait(std::int16_t{0});
    // STOP ended the stalled move: the record is done again and the motor moves normally.
    const Channel& dmov = twin.pv("kbh_pitch.DMOV");
    for (int i = 0; i < 500 && dmov.get<std::int16_t>() != 1; ++i) std::this_thread::sleep_for(10ms);
    CHECK(dmov.get<std::int16_t>() == 1);
    CHECK(m.move_to(0.01).readback == Approx(0.01).margin(2e-4));
}

TEST_CASE("Twin: a limit switch hit during a move is reported") {
    Twin twin(20);
    Motor m(twin.ctx(), twin.motor("kbv_pitch"));
    m.move_to(0.02);
    twin.pv("twin:kbv_pitch:LimitFault").put_wait(std::int16_t{1});  // a high limit switch right here
    CHECK_THROWS_WITH(m.move_to(0.2),
                      Catch::Contains("high limit switch") && Catch::Contains("DT:kbv_pitch.HLS"));
    CHECK(m.position() < 0.1);
}

TEST_CASE("Twin: STOP halts a move within 0.5 s of simulated time") {
    const double scale = 2;
    Twin twin(scale);
    Motor m(twin.ctx(), twin.motor("kbv_pitch"));
    m.move_to(-0.8);
    std::string error;
    std::thread mover([&] {
        try {
            m.move_to(0.8);  // 3.2 s of simulated travel at 0.5 mrad/s
        } catch (const MotorError& e) {
            error = e.what();
        }
    });
    std::this_thread::sleep_for(std::chrono::duration<double>(0.4 / scale));
    const double at_stop = m.position();
    m.stop();
    mover.join();
    CHECK_THAT(error, Catch::Contains("stopped"));
    std::this_thread::sleep_for(std::chrono::duration<double>(0.5 / scale));
    const double halted = m.position();
    // Halting within 0.5 simulated seconds means at most VELO * 0.5 s more travel.
    CHECK(halted - at_stop <= 0.5 * m.info().velocity);
    CHECK(halted < 0.0);
    std::this_thread::sleep_for(std::chrono::duration<double>(0.5 / scale));
    CHECK(m.position() == halted);
    CHECK_FALSE(m.moving());
}

TEST_CASE("Twin: many motors move at once and reach their targets") {
    Twin twin(20);
    Motor a(twin.ctx(), twin.motor("kbv_pitch")), b(twin.ctx(), twin.motor("kbv_trans", 0.01)),
        c(twin.ctx(), twin.motor("kbh_pitch")), d(twin.ctx(), twin.motor("kbh_trans", -0.01));
    const std::vector<double> targets{0.03, -0.02, 0.01, 0.04};
    const auto r = move_all({&a, &b, &c, &d}, targets);
    for (std::size_t i = 0; i < targets.size(); ++i) CHECK(r[i].readback == Approx(targets[i]).margin(2e-4));
    CHECK(r[1].approach == Direction::Positive);
    CHECK(r[3].approach == Direction::Negative);
}

TEST_CASE("Twin: a camera frame has the served size and type and matches the twin's own statistics") {
    Twin twin(20);
    CameraConfig cc;
    cc.prefix = "DT:";
    Camera cam(twin.ctx(), cc);
    const std::int64_t before = cam.counter();
    const Frame f = cam.acquire();
    CHECK(f.counter > before);
    CHECK(f.width == 160);
    CHECK(f.height == 120);
    CHECK(f.type == alignd::imaging::PixelType::u16);
    CHECK(f.counter == twin.pv("cam1:ArrayCounter_RBV").get<std::int32_t>());
    // The twin's Stats plugin analysed the same frame: our analysis of what we read agrees.
    alignd::imaging::Analyzer analyzer;
    const auto stats = analyzer.analyze(f.view());
    REQUIRE(stats.valid);
    CHECK(stats.centroid_x == Approx(twin.pv("Stats1:CentroidX_RBV").get<double>()).margin(1.0));
    CHECK(stats.centroid_y == Approx(twin.pv("Stats1:CentroidY_RBV").get<double>()).margin(1.0));
    double max_value = 0;
    for (std::size_t i = 0; i < f.pixels(); ++i) max_value = std::max(max_value, f.at(i));
    CHECK(max_value >= twin.pv("Stats1:MaxValue_RBV").get<double>());  // ours includes the hot pixels

    // The empty and saturated frame faults arrive as such.
    twin.pv("twin:CameraFault").put_wait(std::string("Empty"));
    const Frame empty = cam.acquire();
    CHECK(std::all_of(empty.bytes.begin(), empty.bytes.end(), [](std::uint8_t b) { return b == 0; }));
    twin.pv("twin:CameraFault").put_wait(std::string("Saturated"));
    const Frame sat = cam.acquire(2);
    CHECK(sat.at(0) == 65535.0);
    CHECK(sat.at(sat.pixels() - 1) == 65535.0);
}

TEST_CASE("Twin: a scalar detector reads the Stats plugin's total") {
    Twin twin(20);
    CameraConfig cc;
    cc.prefix = "DT:";
    Camera cam(twin.ctx(), cc);
    cam.acquire();
    ScalarDetectorConfig dc;
    dc.pv = "DT:Stats1:Total_RBV";
    dc.average = 3;
    ScalarDetector det(twin.ctx(), dc);
    const ScalarReading r = det.read();
    CHECK(r.count == 3);
    CHECK(r.mean > 0);
}
