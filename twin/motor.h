// A simulated stepper motor behind a motor record: trapezoidal moves (VELO, ACCL), the record's
// backlash take-out (BDST), mechanical play (the element lags the motor against the motion),
// settle time, soft limits (HLM/LLM), limit switches, STOP, and injected faults. Time is the
// beamline's simulated clock in seconds, passed in; nothing here reads a wall clock.
#pragma once

#include <cstdint>
#include <vector>

#include "twin/variant.h"

namespace alignd::twin {

// Motor-record MSTA bits (motorRecord.dbd, bit n = 1 << n).
namespace msta {
inline constexpr std::uint32_t direction_positive = 1u << 0;
inline constexpr std::uint32_t done = 1u << 1;
inline constexpr std::uint32_t plus_limit = 1u << 2;
inline constexpr std::uint32_t slip_stall = 1u << 6;
inline constexpr std::uint32_t problem = 1u << 9;
inline constexpr std::uint32_t moving = 1u << 10;
inline constexpr std::uint32_t minus_limit = 1u << 13;
}  // namespace msta

class SimMotor {
public:
    SimMotor(const DofSpec& spec, double position);

    // Starts a move to `target` (EGU) at time t, replacing any move in progress. Returns false and
    // does not move when the target lies outside [LLM, HLM] (the record's LVIO).
    bool move(double target, double t);
    // Halts where the motor is (the controller decelerates within one step) and settles.
    void stop(double t);
    // Brings the motion up to time t. Idempotent for equal t; t never goes backwards.
    void advance(double t);

    double val() const { return val_; }
    double rbv() const;                          // dial position in whole steps of MRES
    double element() const { return element_; }  // where the optics actually are (after the play)
    bool dmov() const { return !moving_ && !settling_; }
    bool movn() const { return moving_; }
    bool hls() const { return hls_; }
    bool lls() const { return lls_; }
    bool lvio() const { return lvio_; }
    std::uint32_t msta() const;
    // Time at which the current move, if unobstructed, will be done (DMOV = 1).
    double done_time() const;

    // Writable record fields.
    double velo = 1.0, accl = 0.2, bdst = 0.0, hlm = 1.0, llm = -1.0, rdbd = 1e-4;
    const DofSpec& spec() const { return spec_; }

    // Faults: a stall keeps the motor from advancing (DMOV stays 0 until STOP or the stall
    // clears); a limit fault puts a limit switch right where the motor is, on the side given
    // (+1 high, -1 low, 0 clears), so the next move that way stops at once with HLS or LLS set.
    void set_stall(bool stalled, double t);
    bool stalled() const { return stalled_; }
    void set_limit_fault(int side);

private:
    struct Leg {
        double from, to, t0, duration, velo, accel;
    };
    double leg_position(const Leg& leg, double t) const;
    Leg make_leg(double from, double to, double t0) const;
    void apply_play();
    void finish(double t);

    DofSpec spec_;
    double pos_;      // dial position (EGU, continuous)
    double element_;  // position of the element behind the play
    double val_;
    double now_ = 0.0;
    std::vector<Leg> legs_;
    bool moving_ = false, settling_ = false, stalled_ = false;
    double settle_until_ = 0.0;
    bool hls_ = false, lls_ = false, lvio_ = false;
    int last_dir_ = 1;
    double high_switch_, low_switch_;
};

}  // namespace alignd::twin
