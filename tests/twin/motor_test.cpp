#include "twin/motor.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace alignd::twin;

namespace {
DofSpec spec() {
    DofSpec s;
    s.name = "m";
    s.egu = "mm";
    s.limit_lo = -1.0;
    s.limit_hi = 1.0;
    s.velo = 0.5;
    s.accl = 0.2;
    s.mres = 1e-4;
    s.lash = 0.01;
    s.settle = 0.1;
    return s;
}
// Advances in 1 ms steps until DMOV; returns the time.
double run(SimMotor& m, double t, double limit = 100.0) {
    while (!m.dmov() && t < limit) m.advance(t += 1e-3);
    return t;
}
}  // namespace

TEST_CASE("A move follows the trapezoid: distance over speed plus the acceleration time, then settles") {
    SimMotor m(spec(), 0.0);
    REQUIRE(m.move(0.5, 0.0));
    CHECK_FALSE(m.dmov());
    CHECK(m.movn());
    m.advance(0.1);  // inside the acceleration ramp: 0.5 a t^2 with a = 2.5 mm/s^2
    CHECK(m.rbv() == Approx(0.5 * 2.5 * 0.01).margin(1e-4));
    m.advance(0.6);  // cruising at VELO
    CHECK(m.rbv() == Approx(0.05 + 0.5 * 0.4).margin(1e-4));
    m.advance(1.2);  // 0.5 / 0.5 + 0.2 = 1.2 s: at the target, settling
    CHECK(m.rbv() == Approx(0.5));
    CHECK_FALSE(m.movn());
    CHECK_FALSE(m.dmov());
    m.advance(1.31);
    CHECK(m.dmov());
    CHECK((m.msta() & msta::done) != 0);
    CHECK((m.msta() & msta::direction_positive) != 0);
}

TEST_CASE("A short move never reaches full speed and takes 2 sqrt(d/a)") {
    SimMotor m(spec(), 0.0);
    REQUIRE(m.move(0.01, 0.0));
    CHECK(m.done_time() == Approx(2.0 * std::sqrt(0.01 / 2.5) + 0.1));
}

TEST_CASE("Backlash leaves the element half the play behind the motor, on the side it came from") {
    SimMotor m(spec(), 0.0);
    m.move(0.3, 0.0);
    double t = run(m, 0.0);
    CHECK(m.rbv() == Approx(0.3));
    CHECK(m.element() == Approx(0.3 - 0.005));
    m.move(0.5, t);
    t = run(m, t);
    m.move(0.3, t);  // from above
    t = run(m, t);
    CHECK(m.rbv() == Approx(0.3));
    CHECK(m.element() == Approx(0.3 + 0.005));
    // A reversal shorter than the play does not move the element at all.
    m.move(0.304, t);
    t = run(m, t);
    CHECK(m.element() == Approx(0.305));
}

TEST_CASE("With BDST the motor always makes its final approach from one side, so the element repeats") {
    for (double start : {-0.4, 0.6}) {
        SimMotor m(spec(), start);
        m.bdst = 0.05;  // final approach upwards
        m.move(0.2, 0.0);
        run(m, 0.0);
        CHECK(m.rbv() == Approx(0.2));
        CHECK(m.element() == Approx(0.2 - 0.005));
    }
}

TEST_CASE("A target outside the soft limits is refused and nothing moves") {
    SimMotor m(spec(), 0.1);
    CHECK_FALSE(m.move(1.5, 0.0));
    CHECK(m.lvio());
    CHECK(m.dmov());
    CHECK(m.rbv() == Approx(0.1));
    m.hlm = 0.2;
    CHECK_FALSE(m.move(0.3, 0.0));
    CHECK(m.move(0.2, 0.0));
    CHECK_FALSE(m.lvio());
}

TEST_CASE("A limit switch stops the motor where it trips and is reported in HLS and MSTA") {
    SimMotor m(spec(), 0.0);
    m.hlm = 5.0;  // soft limit beyond the switch at 1.04
    REQUIRE(m.move(2.0, 0.0));
    run(m, 0.0);
    CHECK(m.hls());
    CHECK(m.rbv() == Approx(1.04).margin(1e-3));
    CHECK((m.msta() & msta::plus_limit) != 0);
    m.move(0.0, 10.0);  // moving off the switch clears it
    run(m, 10.0);
    CHECK_FALSE(m.hls());
}

TEST_CASE("A limit fault puts the switch where the motor is: the next move that way stops at once") {
    SimMotor m(spec(), 0.2);
    m.set_limit_fault(-1);
    CHECK(m.lls());
    m.move(-0.5, 0.0);
    run(m, 0.0);
    CHECK(m.lls());
    CHECK(m.rbv() == Approx(0.2).margin(1e-3));
    CHECK((m.msta() & msta::minus_limit) != 0);
    m.move(0.4, 1.0);  // away from the switch is fine
    run(m, 1.0);
    CHECK(m.rbv() == Approx(0.4));
    CHECK_FALSE(m.lls());
}

TEST_CASE("STOP halts a move where the motor is") {
    SimMotor m(spec(), 0.0);
    m.move(0.9, 0.0);
    m.advance(0.5);
    const double where = m.rbv();
    m.stop(0.5);
    CHECK_FALSE(m.movn());
    run(m, 0.5);
    CHECK(m.rbv() == Approx(where).margin(1e-4));
    CHECK(m.rbv() < 0.9);
}

TEST_CASE("A stalled motor makes no progress and never reports done until stopped") {
    SimMotor m(spec(), 0.0);
    m.set_stall(true, 0.0);
    m.move(0.5, 0.0);
    m.advance(50.0);
    CHECK(m.rbv() == Approx(0.0).margin(1e-9));
    CHECK_FALSE(m.dmov());
    CHECK((m.msta() & msta::slip_stall) != 0);
    m.stop(50.0);
    m.advance(51.0);
    CHECK(m.dmov());
    // Once the stall clears, the motor moves again.
    m.set_stall(false, 51.0);
    m.move(0.5, 51.0);
    run(m, 51.0);
    CHECK(m.rbv() == Approx(0.5));
}

TEST_CASE("The readback comes in whole steps of MRES") {
    DofSpec s = spec();
    s.mres = 0.01;
    SimMotor m(s, 0.0);
    m.move(0.123, 0.0);
    run(m, 0.0);
    CHECK(m.rbv() == Approx(0.12));
}
