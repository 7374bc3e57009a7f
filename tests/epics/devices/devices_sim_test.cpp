// Devices against a motor-record and areaDetector simulation served by the project's CA server.
#include <catch2/catch.hpp>

#include <cstring>
#include <thread>

#include "epics/camera.h"
#include "epics/motor.h"
#include "epics/scalar_detector.h"
#include "tests/epics/client/loopback.h"
#include "tests/epics/devices/sim.h"

using namespace alignd::epics;
using alignd::test::Loopback;
using alignd::test::SimCamera;
using alignd::test::SimMotor;

namespace {
MotorConfig record(const std::string& pv, double lo = -5, double hi = 5, double backlash = 0) {
    MotorConfig c;
    c.dof = pv;
    c.record = pv;
    c.limit_low = lo;
    c.limit_high = hi;
    c.backlash = backlash;
    c.timeout_margin = 3;
    return c;
}
}  // namespace

TEST_CASE("A motor record is read at connect and a move arrives within RDBD, direction recorded") {
    Loopback lb;
    SimMotor sim(*lb.server, "SIM:m1", 0.0, 4.0, 0.005);
    Motor m(lb.ctx, record("SIM:m1"));
    CHECK(m.info().is_record);
    CHECK(m.info().velocity == 4.0);
    CHECK(m.info().retry_deadband == 0.005);
    CHECK(m.info().high_limit == 10);
    CHECK(m.info().low_limit == -10);
    CHECK(m.info().acceleration == Approx(0.1));
    CHECK(m.info().resolution == Approx(0.0001));
    CHECK(m.info().units == "mm");
    const MoveResult r = m.move_to(0.8);
    CHECK(r.readback == Approx(0.8).margin(0.005));
    CHECK(r.approach == Direction::Positive);
    CHECK_FALSE(r.overshoot);
    CHECK(m.position() == Approx(0.8).margin(0.005));
    CHECK(m.move_to(0.2).approach == Direction::Negative);
    CHECK(m.last_approach() == Direction::Negative);
    CHECK_FALSE(m.moving());
    // The timeout grows with the distance at VELO.
    CHECK(m.move_timeout(8.0) > m.move_timeout(0.1));
}

TEST_CASE("With backlash every target is approached from one side, so it settles at one place") {
    Loopback lb;
    SimMotor plain(*lb.server, "SIM:plain", 0.0, 4.0, 0.01);
    SimMotor corrected(*lb.server, "SIM:corr", 0.0, 4.0, 0.01);
    plain.play = corrected.play = 0.004;
    Motor a(lb.ctx, record("SIM:plain"));
    Motor b(lb.ctx, record("SIM:corr", -5, 5, 0.2));

    a.move_to(1.0);
    const double from_below = a.position();
    a.move_to(2.0);
    const MoveResult down = a.move_to(1.0);
    const double from_above = a.position();
    CHECK(down.approach == Direction::Negative);
    CHECK(from_above - from_below == Approx(0.008).margin(1e-6));  // twice the play

    b.move_to(1.0);
    const double b_below = b.position();
    b.move_to(2.0);
    const MoveResult r = b.move_to(1.0);
    CHECK(r.overshoot);
    CHECK(r.approach == Direction::Positive);
    CHECK(b.position() == Approx(b_below).margin(1e-9));
    // A short move in the approach direction goes straight.
    const MoveResult small = b.move_to(1.1);
    CHECK_FALSE(small.overshoot);
    CHECK(small.approach == Direction::Positive);
}

TEST_CASE("A stalled motor times out with an error naming the DOF and is stopped") {
    Loopback lb;
    SimMotor sim(*lb.server, "SIM:stuck", 0.0, 10.0);
    sim.stall = true;
    MotorConfig c = record("SIM:stuck");
    c.timeout_factor = 1;
    c.timeout_margin = 0.3;
    Motor m(lb.ctx, c);
    try {
        m.move_to(1.0);
        FAIL("a stalled move succeeded");
    } catch (const MotorError& e) {
        CHECK(e.dof() == "SIM:stuck");
        CHECK_THAT(e.what(), Catch::Contains("did not complete") && Catch::Contains("stopped"));
    }
    // The STOP put reached the record: the pending move completed and DMOV is back.
    CHECK_FALSE(m.moving());
}

TEST_CASE("A limit switch hit during a move is reported") {
    Loopback lb;
    SimMotor sim(*lb.server, "SIM:lim", 0.0, 10.0);
    sim.hls_at = 0.5;
    Motor m(lb.ctx, record("SIM:lim"));
    CHECK_THROWS_WITH(m.move_to(1.0), Catch::Contains("high limit switch") && Catch::Contains("SIM:lim.HLS"));
    CHECK(sim.position() < 0.6);
}

TEST_CASE("STOP halts a move in progress, and the move reports that it was stopped") {
    Loopback lb;
    SimMotor sim(*lb.server, "SIM:stop", 0.0, 1.0);
    Motor m(lb.ctx, record("SIM:stop"));
    std::string error;
    std::thread mover([&] {
        try {
            m.move_to(4.0);
        } catch (const MotorError& e) {
            error = e.what();
        }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    m.stop();
    mover.join();
    CHECK_THAT(error, Catch::Contains("stopped"));
    const double at = sim.position();
    CHECK(at < 2.0);  // at 1 mm/s it was nowhere near 4 mm
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    CHECK(sim.position() == at);  // and it stays halted
    CHECK_FALSE(m.moving());
}

TEST_CASE("No put ever leaves the caller's hard limits, not even for the backlash overshoot") {
    Loopback lb;
    SimMotor sim(*lb.server, "SIM:safe", 0.0, 10.0);
    Motor m(lb.ctx, record("SIM:safe", -1, 1, 0.5));
    CHECK_THROWS_WITH(m.move_to(1.5), Catch::Contains("outside the hard limits"));
    CHECK_THROWS_AS(m.move_to(-1.01), MotorError);
    CHECK(sim.moves() == 0);
    // target - backlash = -1.3 is beyond the low limit: the overshoot stops at the limit.
    m.move_to(0.5);
    const int before = sim.moves();
    const MoveResult r = m.move_to(-0.8);
    CHECK(r.overshoot);
    CHECK(sim.moves() == before + 2);
    CHECK(sim.position() >= -1.0);
    CHECK(r.readback == Approx(-0.8).margin(0.01));
    CHECK_THROWS_AS(Motor(lb.ctx, record("SIM:safe", 1, -1)), MotorError);  // no range at all
}

TEST_CASE("Many motors move at once, and one failure stops the others") {
    Loopback lb;
    SimMotor s1(*lb.server, "SIM:g1", 0.0, 2.0), s2(*lb.server, "SIM:g2", 0.0, 2.0),
        s3(*lb.server, "SIM:g3", 0.0, 2.0);
    Motor m1(lb.ctx, record("SIM:g1")), m2(lb.ctx, record("SIM:g2")),
        m3(lb.ctx, record("SIM:g3", -5, 5, 0.1));
    const auto results = move_all({&m1, &m2, &m3}, {0.5, -0.5, 0.3});
    REQUIRE(results.size() == 3);
    CHECK(results[0].readback == Approx(0.5).margin(0.01));
    CHECK(results[1].readback == Approx(-0.5).margin(0.01));
    CHECK(results[2].readback == Approx(0.3).margin(0.01));
    CHECK(results[2].approach == Direction::Positive);

    // One target outside its limits: nothing moves at all.
    const int moves = s1.moves() + s2.moves() + s3.moves();
    CHECK_THROWS_AS(move_all({&m1, &m2, &m3}, {0.1, 9.0, 0.1}), MotorError);
    CHECK(s1.moves() + s2.moves() + s3.moves() == moves);

    // A limit switch on one motor during a long group move stops the other two early.
    s2.hls_at = 0.7;
    CHECK_THROWS_WITH(move_all({&m1, &m2, &m3}, {4.0, 4.0, 4.0}), Catch::Contains("SIM:g2"));
    CHECK(s1.position() < 3.0);
    CHECK(s3.position() < 3.0);
}

TEST_CASE("A plain setpoint/readback pair moves within its tolerance after the settle time") {
    Loopback lb;
    alignd::epics::SharedPV sp(NativeType::Double, 1, 0.0), rb(NativeType::Double, 1, 0.0);
    sp.on_put([rb](alignd::epics::PutOperation op) mutable {
        rb.post(op.value().as_double() + 0.001);  // a readback that lands slightly off
        op.complete();
    });
    lb.server->add("SIM:pair:SP", sp);
    lb.server->add("SIM:pair:RB", rb);
    MotorConfig c;
    c.dof = "pair";
    c.setpoint = "SIM:pair:SP";
    c.readback = "SIM:pair:RB";
    c.tolerance = 0.002;
    c.settle = 0.05;
    c.speed = 1;
    c.limit_low = -2;
    c.limit_high = 2;
    Motor m(lb.ctx, c);
    CHECK_FALSE(m.info().is_record);
    const MoveResult r = m.move_to(1.5);
    CHECK(r.readback == Approx(1.501));
    c.tolerance = 0.0005;
    Motor strict(lb.ctx, c);
    CHECK_THROWS_WITH(strict.move_to(1.0), Catch::Contains("SIM:pair:RB"));
}

TEST_CASE("A triggered camera frame matches the camera's model pixel for pixel") {
    Loopback lb;
    SimCamera sim(*lb.server, "SIM:");
    CameraConfig cc;
    cc.prefix = "SIM:";
    Channel mode(lb.ctx, "SIM:cam1:ImageMode");
    CHECK(mode.get<std::uint16_t>() == 2);  // areaDetector's default, Continuous
    Camera cam(lb.ctx, cc);
    CHECK(mode.get<EnumValue>().text == "Single");  // set at connect for Acquire triggering
    const Frame f = cam.acquire();
    CHECK(f.width == sim.width);
    CHECK(f.height == sim.height);
    CHECK(f.type == alignd::imaging::PixelType::u16);
    CHECK(f.counter == 1);
    const auto expect = sim.model(1);
    REQUIRE(f.bytes.size() == expect.size() * 2);
    CHECK(std::memcmp(f.bytes.data(), expect.data(), f.bytes.size()) == 0);
    const auto v = f.view();
    CHECK(v.width == sim.width);
    CHECK(alignd::imaging::byte_size(v) == f.bytes.size());
    // The brightest pixel is where the model puts the spot.
    std::size_t best = 0;
    for (std::size_t i = 0; i < f.pixels(); ++i)
        if (f.at(i) > f.at(best)) best = i;
    CHECK(static_cast<int>(best) % f.width == 30);
    CHECK(static_cast<int>(best) / f.width == 20);
}

TEST_CASE("A camera averages N frames and subtracts a dark frame") {
    Loopback lb;
    SimCamera sim(*lb.server, "SIM:");
    CameraConfig cc;
    cc.prefix = "SIM:";
    Camera cam(lb.ctx, cc);
    const Frame avg = cam.acquire(4);  // frames 1..4
    CHECK(avg.averaged == 4);
    CHECK(avg.type == alignd::imaging::PixelType::f64);
    std::vector<double> expect(avg.pixels(), 0.0);
    for (int n = 1; n <= 4; ++n) {
        const auto f = sim.model(n);
        for (std::size_t i = 0; i < f.size(); ++i) expect[i] += f[i] / 4.0;
    }
    for (std::size_t i : {std::size_t{0}, std::size_t{20 * 64 + 30}, avg.pixels() - 1})
        CHECK(avg.at(i) == Approx(expect[i]));

    CHECK_THROWS_AS(cam.acquire(1, true), CameraError);  // no dark frame yet
    const Frame& dark = cam.capture_dark(2);             // frames 5, 6
    CHECK(dark.averaged == 2);
    const Frame d = cam.acquire(1, true);  // frame 7 minus mean(5, 6)
    const auto f7 = sim.model(7), f5 = sim.model(5), f6 = sim.model(6);
    for (std::size_t i : {std::size_t{0}, std::size_t{20 * 64 + 30}})
        CHECK(d.at(i) == Approx(f7[i] - (f5[i] + f6[i]) / 2.0));
}

TEST_CASE("A free-running camera is read once ArrayCounter_RBV has advanced past the call") {
    Loopback lb;
    SimCamera sim(*lb.server, "SIM:");
    Channel trigger(lb.ctx, "SIM:cam1:Acquire");
    trigger.wait_connected();
    std::atomic<bool> run{true};
    std::thread free_running([&] {
        while (run) {
            try {
                trigger.put_wait(std::uint16_t{1}, 5.0);
            } catch (const std::exception&) {
            }
        }
    });
    CameraConfig cc;
    cc.prefix = "SIM:";
    cc.trigger = Trigger::Counter;
    cc.skip_frames = 1;
    Camera cam(lb.ctx, cc);
    const std::int64_t before = cam.counter();
    const Frame f = cam.acquire();
    run = false;
    free_running.join();
    CHECK(f.counter >= before + 2);
    CHECK(f.width == sim.width);
}

TEST_CASE("A scalar detector averages N readings after its settle delay") {
    Loopback lb;
    alignd::epics::SharedPV total(NativeType::Double, 1, 1234.5);
    lb.server->add("SIM:Stats1:Total_RBV", total);
    ScalarDetectorConfig c;
    c.pv = "SIM:Stats1:Total_RBV";
    c.average = 3;
    c.settle = 0.01;
    ScalarDetector det(lb.ctx, c);
    const ScalarReading r = det.read();
    CHECK(r.count == 3);
    CHECK(r.mean == 1234.5);
    CHECK(r.std_error == 0.0);
    c.average = 0;
    CHECK_THROWS_AS(ScalarDetector(lb.ctx, c), alignd::InvalidInput);
}
