// Motor: one degree of freedom over Channel Access, either an EPICS motor record (VAL, RBV, DMOV,
// STOP, HLM/LLM, HLS/LLS, VELO, ACCL, BDST, MRES, RDBD, MSTA, EGU) or a plain setpoint/readback
// pair with a tolerance and a settle time.
//
// A move is a put-callback on the setpoint (the motor record completes it when DMOV returns to 1),
// waited for with a timeout derived from distance and speed, then verified: DMOV set, the readback
// within RDBD (or the configured tolerance) of the target, no limit switch, no MSTA problem bit.
// With a backlash distance the final approach always comes from one side: the motor first goes
// to target - backlash, then to the target. No put ever leaves the hard limits the caller gives.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "epics/client.h"

namespace alignd::epics {

// A move that failed or could not be made safely; the message names the DOF and the PV.
class MotorError : public Error {
public:
    MotorError(const std::string& dof, const std::string& message);
    const std::string& dof() const { return dof_; }

private:
    std::string dof_;
};

struct MotorConfig {
    std::string dof;  // the DOF's name, for messages
    // Either a motor record (PV name without field) ...
    std::string record;
    // ... or a plain pair (used when `record` is empty).
    std::string setpoint;
    std::string readback;

    // Hard limits (EGU) that no put may ever leave. Required: a Motor without them refuses to move.
    double limit_low = 0;
    double limit_high = 0;
    // Final-approach overshoot (EGU): > 0 approaches every target from below (moving +), < 0 from
    // above. 0 means no backlash correction. Independent of the record's own BDST.
    double backlash = 0;
    // Arrival tolerance (EGU). For a motor record 0 means RDBD (or MRES when RDBD is 0).
    double tolerance = 0;
    double settle = 0;  // seconds to wait after arrival before verifying
    // Speed (EGU/s) for the timeout of a plain pair; a motor record's VELO is used otherwise.
    double speed = 0;
    // timeout = factor * (distance / speed + 2 * acceleration + settle) + margin.
    double timeout_factor = 2.0;
    double timeout_margin = 5.0;
    double connect_timeout = 5.0;
};

enum class Direction { None, Positive, Negative };
std::string to_string(Direction d);

// What a motor record reported at connect (and the caller's values for a plain pair).
struct MotorInfo {
    bool is_record = false;
    double high_limit = 0, low_limit = 0;  // HLM, LLM
    double velocity = 0;                   // VELO, EGU/s
    double acceleration = 0;               // ACCL, seconds to reach VELO
    double backlash_distance = 0;          // BDST (the record's own backlash, dial EGU)
    double resolution = 0;                 // MRES
    double retry_deadband = 0;             // RDBD
    std::string units;                     // EGU
};

struct MoveResult {
    double target = 0;
    double readback = 0;
    Direction approach = Direction::None;  // the direction of the final approach
    bool overshoot = false;                // true when the move went via target - backlash
    double seconds = 0;
};

class Motor {
public:
    // Creates the channels, waits for them and reads the record's fields. Throws MotorError.
    Motor(const Context& ctx, MotorConfig config);
    ~Motor();
    Motor(Motor&&) noexcept;
    Motor& operator=(Motor&&) noexcept;

    const MotorConfig& config() const;
    const MotorInfo& info() const;
    double position() const;  // the readback
    bool moving() const;      // DMOV == 0 (record) / false for a plain pair

    // Moves and verifies arrival; blocks. Throws MotorError (outside limits, timeout, limit
    // switch, problem bit, not in position) after stopping the motor when it was moving.
    MoveResult move_to(double target);
    // The timeout move_to() would use for a move of `distance`.
    double move_timeout(double distance) const;
    // STOP (record) or a put of the current readback (plain pair). A move in progress ends with a
    // MotorError saying it was stopped.
    void stop();
    Direction last_approach() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Moves every motor to its target at the same time (one thread each) and waits for all. When
// one fails, the others are stopped and a MotorError listing every failure is thrown.
std::vector<MoveResult> move_all(const std::vector<Motor*>& motors, const std::vector<double>& targets);

}  // namespace alignd::epics
