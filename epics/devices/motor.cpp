// Motor: motor-record or setpoint/readback moves with backlash approach and verified arrival.
#include "epics/motor.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace alignd::epics {

namespace {

using Clock = std::chrono::steady_clock;

// MSTA bits (motor record documentation, numbered from 1 there): SLIP_STALL is bit 7, PROBLEM
// bit 10, COMM_ERR bit 13; any of them means the controller does not vouch for the position.
constexpr std::uint32_t kMstaSlipStall = 1u << 6;
constexpr std::uint32_t kMstaProblem = 1u << 9;
constexpr std::uint32_t kMstaCommErr = 1u << 12;

std::string fmt_num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

void sleep_seconds(double s) {
    if (s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

}  // namespace

MotorError::MotorError(const std::string& dof, const std::string& message)
    : Error("motor '" + dof + "': " + message), dof_(dof) {}

std::string to_string(Direction d) {
    switch (d) {
        case Direction::Positive:
            return "positive";
        case Direction::Negative:
            return "negative";
        default:
            return "none";
    }
}

struct Motor::Impl {
    MotorConfig cfg;
    MotorInfo info;
    std::optional<Channel> val, rbv, dmov, stop, hls, lls, msta;
    std::atomic<bool> stop_requested{false};
    std::atomic<int> last_approach{static_cast<int>(Direction::None)};

    std::string field(const char* f) const { return cfg.record + "." + f; }
    const Channel& setpoint() const { return *val; }
    const Channel& readback() const { return *rbv; }

    [[noreturn]] void fail(const std::string& msg) const { throw MotorError(cfg.dof, msg); }

    double tolerance() const {
        if (cfg.tolerance > 0) return cfg.tolerance;
        if (info.retry_deadband > 0) return info.retry_deadband;
        return std::abs(info.resolution) > 0 ? std::abs(info.resolution) : 1e-9;
    }

    void check_limits(double target, const char* what) const {
        if (!(target >= cfg.limit_low && target <= cfg.limit_high))
            fail(std::string(what) + " " + fmt_num(target) + " is outside the hard limits [" +
                 fmt_num(cfg.limit_low) + ", " + fmt_num(cfg.limit_high) + "]; nothing was moved");
        if (info.is_record && info.high_limit > info.low_limit &&
            !(target >= info.low_limit && target <= info.high_limit))
            fail(std::string(what) + " " + fmt_num(target) +
                 " is outside the record's soft limits LLM/HLM [" + fmt_num(info.low_limit) + ", " +
                 fmt_num(info.high_limit) + "] of " + cfg.record);
    }

    double timeout(double distance) const {
        const double v = info.velocity > 0 ? info.velocity : 0;
        const double travel = v > 0 ? std::abs(distance) / v : 30.0;
        return cfg.timeout_factor * (travel + 2 * info.acceleration + cfg.settle) + cfg.timeout_margin;
    }

    // One put-callback leg, waited for and checked for stop, limit switches and problem bits.
    void leg(double target, double from) {
        check_limits(target, "target");
        const double t = timeout(target - from);
        PutCompletion done = setpoint().put_callback(target);
        if (!done.wait(t)) {
            halt();
            fail("move to " + fmt_num(target) + " did not complete within " + fmt_num(t) +
                 " s (stalled? readback " + fmt_num(readback().get<double>()) + ", PV " + setpoint().name() +
                 "); the motor was stopped");
        }
        if (stop_requested)
            fail("move to " + fmt_num(target) + " was stopped at " + fmt_num(readback().get<double>()));
        if (!info.is_record) wait_in_position(target, t);
        check_health(target);
    }

    // A plain pair has no DMOV: the readback must come within tolerance before the timeout.
    void wait_in_position(double target, double t) {
        const auto deadline =
            Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t));
        for (;;) {
            const double r = readback().get<double>();
            if (std::abs(r - target) <= tolerance()) return;
            if (stop_requested) fail("move to " + fmt_num(target) + " was stopped at " + fmt_num(r));
            if (Clock::now() > deadline)
                fail("readback " + readback().name() + " = " + fmt_num(r) + " did not reach " +
                     fmt_num(target) + " within " + fmt_num(t) + " s");
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }

    void check_health(double target) const {
        if (!info.is_record) return;
        if (hls->get<std::int16_t>() != 0)
            fail("high limit switch " + hls->name() + " is active at " + fmt_num(readback().get<double>()) +
                 " (target " + fmt_num(target) + ")");
        if (lls->get<std::int16_t>() != 0)
            fail("low limit switch " + lls->name() + " is active at " + fmt_num(readback().get<double>()) +
                 " (target " + fmt_num(target) + ")");
        const auto m = static_cast<std::uint32_t>(msta->get<double>());
        if (m & (kMstaProblem | kMstaCommErr | kMstaSlipStall)) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "0x%x", m);
            fail(std::string("controller reports a problem: ") + msta->name() + " = " + buf);
        }
    }

    void halt() {
        try {
            if (info.is_record) {
                stop->put(std::int16_t{1});
            } else {
                setpoint().put(readback().get<double>());
            }
        } catch (const std::exception& e) {
            spdlog::error("motor '{}': cannot stop: {}", cfg.dof, e.what());
        }
    }
};

Motor::Motor(const Context& ctx, MotorConfig config) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.cfg = std::move(config);
    if (m.cfg.dof.empty()) m.cfg.dof = m.cfg.record.empty() ? m.cfg.setpoint : m.cfg.record;
    if (!(m.cfg.limit_high > m.cfg.limit_low))
        m.fail("hard limits [" + fmt_num(m.cfg.limit_low) + ", " + fmt_num(m.cfg.limit_high) +
               "] are not a range");
    m.info.is_record = !m.cfg.record.empty();
    if (m.info.is_record) {
        m.val.emplace(ctx, m.field("VAL"));
        m.rbv.emplace(ctx, m.field("RBV"));
        m.dmov.emplace(ctx, m.field("DMOV"));
        m.stop.emplace(ctx, m.field("STOP"));
        m.hls.emplace(ctx, m.field("HLS"));
        m.lls.emplace(ctx, m.field("LLS"));
        m.msta.emplace(ctx, m.field("MSTA"));
    } else {
        if (m.cfg.setpoint.empty() || m.cfg.readback.empty())
            m.fail("needs either a motor record or both a setpoint and a readback PV");
        if (!(m.cfg.tolerance > 0)) m.fail("a setpoint/readback pair needs a positive tolerance");
        m.val.emplace(ctx, m.cfg.setpoint);
        m.rbv.emplace(ctx, m.cfg.readback);
    }
    try {
        for (auto* ch : {&m.val, &m.rbv, &m.dmov, &m.stop, &m.hls, &m.lls, &m.msta})
            if (*ch) (*ch)->wait_connected(m.cfg.connect_timeout);
        if (m.info.is_record) {
            // Read once at connect: the limits, speed and deadband that shape every move.
            auto read = [&](const char* f) {
                return Channel(ctx, m.field(f)).get<double>(m.cfg.connect_timeout);
            };
            m.info.high_limit = read("HLM");
            m.info.low_limit = read("LLM");
            m.info.velocity = read("VELO");
            m.info.acceleration = read("ACCL");
            m.info.backlash_distance = read("BDST");
            m.info.resolution = read("MRES");
            m.info.retry_deadband = read("RDBD");
            m.info.units = Channel(ctx, m.field("EGU")).get<std::string>(m.cfg.connect_timeout);
        } else {
            m.info.velocity = m.cfg.speed;
            m.info.units = m.val->control(m.cfg.connect_timeout).units;
        }
    } catch (const CaError& e) {
        m.fail(std::string("cannot connect: ") + e.what());
    }
    spdlog::info("motor '{}' connected: {} {} at {} {} (VELO {}, RDBD {}, limits [{}, {}])", m.cfg.dof,
                 m.info.is_record ? "motor record" : "setpoint/readback", m.val->name(), position(),
                 m.info.units, m.info.velocity, m.info.retry_deadband, m.cfg.limit_low, m.cfg.limit_high);
}

Motor::~Motor() = default;
Motor::Motor(Motor&&) noexcept = default;
Motor& Motor::operator=(Motor&&) noexcept = default;

const MotorConfig& Motor::config() const {
    return impl_->cfg;
}
const MotorInfo& Motor::info() const {
    return impl_->info;
}
double Motor::position() const {
    return impl_->readback().get<double>();
}
bool Motor::moving() const {
    return impl_->info.is_record && impl_->dmov->get<std::int16_t>() == 0;
}
double Motor::move_timeout(double distance) const {
    return impl_->timeout(distance);
}
Direction Motor::last_approach() const {
    return static_cast<Direction>(impl_->last_approach.load());
}

void Motor::stop() {
    impl_->stop_requested = true;
    impl_->halt();
}

MoveResult Motor::move_to(double target) {
    Impl& m = *impl_;
    const auto t0 = Clock::now();
    m.stop_requested = false;
    m.check_limits(target, "target");
    const double from = position();
    MoveResult r;
    r.target = target;
    const double d = target - from;
    const double b = m.cfg.backlash;
    // Backlash: the last leg always travels in the direction of sign(b). A short move already in
    // that direction needs no overshoot (as the motor record's own BDST rule).
    bool via = b != 0 && !(d * b > 0 && std::abs(d) <= std::abs(b));
    double first = target - b;
    if (via) {
        // Never leave the hard limits, not even for the overshoot: shorten it at a limit.
        first = std::clamp(first, m.cfg.limit_low, m.cfg.limit_high);
        if (std::abs(first - target) <= m.tolerance()) via = false;
    }
    try {
        if (via) {
            m.leg(first, from);
            m.leg(target, first);
            r.approach = (target - first) > 0 ? Direction::Positive : Direction::Negative;
            r.overshoot = true;
        } else {
            m.leg(target, from);
            r.approach = d > 0 ? Direction::Positive : (d < 0 ? Direction::Negative : Direction::None);
        }
        sleep_seconds(m.cfg.settle);
        const double rb = position();
        if (m.info.is_record && m.dmov->get<std::int16_t>() != 1)
            m.fail("DMOV is not 1 after the move to " + fmt_num(target) + " completed");
        m.check_health(target);
        if (std::abs(rb - target) > m.tolerance())
            m.fail("not in position: readback " + fmt_num(rb) + " " + m.info.units + ", target " +
                   fmt_num(target) + ", tolerance " + fmt_num(m.tolerance()));
        r.readback = rb;
    } catch (const CaError& e) {
        m.halt();
        m.fail(std::string("move to ") + fmt_num(target) + " failed: " + e.what());
    }
    m.last_approach = static_cast<int>(r.approach);
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    spdlog::debug("motor '{}' at {} (target {}, approach {}{}) in {:.3f} s", m.cfg.dof, r.readback, target,
                  to_string(r.approach), r.overshoot ? ", via overshoot" : "", r.seconds);
    return r;
}

std::vector<MoveResult> move_all(const std::vector<Motor*>& motors, const std::vector<double>& targets) {
    if (motors.size() != targets.size())
        throw InvalidInput("move_all: " + std::to_string(motors.size()) + " motors but " +
                           std::to_string(targets.size()) + " targets");
    // Check every target before anything moves, so a bad point moves nothing at all.
    for (std::size_t i = 0; i < motors.size(); ++i) {
        const auto& c = motors[i]->config();
        if (!(targets[i] >= c.limit_low && targets[i] <= c.limit_high))
            throw MotorError(c.dof, "target " + fmt_num(targets[i]) + " is outside the hard limits [" +
                                        fmt_num(c.limit_low) + ", " + fmt_num(c.limit_high) +
                                        "]; nothing was moved");
    }
    std::vector<MoveResult> results(motors.size());
    std::vector<std::string> errors(motors.size());
    std::vector<bool> finished(motors.size(), false);
    std::mutex mu;
    std::condition_variable cv;
    bool any_failed = false;
    std::vector<std::thread> threads;
    threads.reserve(motors.size());
    for (std::size_t i = 0; i < motors.size(); ++i) {
        threads.emplace_back([&, i] {
            std::string err;
            MoveResult r;
            try {
                r = motors[i]->move_to(targets[i]);
            } catch (const std::exception& e) {
                err = e.what();
            }
            std::lock_guard lk(mu);
            results[i] = r;
            errors[i] = err;
            finished[i] = true;
            if (!err.empty()) any_failed = true;
            cv.notify_all();
        });
    }
    {
        std::unique_lock lk(mu);
        cv.wait(lk, [&] {
            return any_failed || std::all_of(finished.begin(), finished.end(), [](bool f) { return f; });
        });
        if (any_failed) {
            for (std::size_t i = 0; i < motors.size(); ++i)
                if (!finished[i]) motors[i]->stop();
        }
    }
    for (auto& t : threads) t.join();
    std::string msg;
    for (std::size_t i = 0; i < motors.size(); ++i)
        if (!errors[i].empty()) msg += (msg.empty() ? "" : "; ") + errors[i];
    if (!msg.empty()) throw MotorError("group", msg);
    return results;
}

}  // namespace alignd::epics
