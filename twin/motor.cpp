#include "twin/motor.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace alignd::twin {

SimMotor::SimMotor(const DofSpec& spec, double position)
    : velo(spec.velo),
      accl(spec.accl),
      hlm(spec.limit_hi),
      llm(spec.limit_lo),
      rdbd(spec.rdbd),
      spec_(spec),
      pos_(position),
      // As if the last move had been upwards: the element trails by half the play.
      element_(position - 0.5 * spec.lash),
      val_(position) {
    // The switches sit 2 % of the travel range beyond the soft limits.
    const double margin = 0.02 * (spec.limit_hi - spec.limit_lo);
    high_switch_ = spec.limit_hi + margin;
    low_switch_ = spec.limit_lo - margin;
}

double SimMotor::rbv() const {
    const double mres = spec_.mres > 0 ? spec_.mres : 1e-9;
    return std::round(pos_ / mres) * mres;
}

std::uint32_t SimMotor::msta() const {
    std::uint32_t m = 0;
    if (last_dir_ > 0) m |= msta::direction_positive;
    if (dmov()) m |= msta::done;
    if (hls_) m |= msta::plus_limit;
    if (lls_) m |= msta::minus_limit;
    if (moving_) m |= msta::moving;
    if (stalled_ && moving_) m |= msta::slip_stall;
    return m;
}

SimMotor::Leg SimMotor::make_leg(double from, double to, double t0) const {
    const double v = std::max(velo, 1e-12);
    const double a = v / std::max(accl, 1e-3);
    const double dist = std::abs(to - from);
    // Trapezoid: accelerate for v/a, cruise, decelerate; a triangle when too short to reach v.
    const double duration = dist >= v * v / a ? dist / v + v / a : 2.0 * std::sqrt(dist / a);
    return {from, to, t0, duration, v, a};
}

double SimMotor::leg_position(const Leg& l, double t) const {
    const double tau = std::clamp(t - l.t0, 0.0, l.duration);
    const double dist = std::abs(l.to - l.from), dir = l.to >= l.from ? 1.0 : -1.0;
    double s;
    const double ta = l.velo / l.accel;
    if (dist >= l.velo * ta) {
        if (tau < ta)
            s = 0.5 * l.accel * tau * tau;
        else if (tau < l.duration - ta)
            s = 0.5 * l.velo * ta + l.velo * (tau - ta);
        else {
            const double r = l.duration - tau;
            s = dist - 0.5 * l.accel * r * r;
        }
    } else {
        const double half = 0.5 * l.duration;
        if (tau < half)
            s = 0.5 * l.accel * tau * tau;
        else {
            const double r = l.duration - tau;
            s = dist - 0.5 * l.accel * r * r;
        }
    }
    return l.from + dir * std::min(s, dist);
}

// Mechanical play as a hysteresis (play) operator: the element only moves once the motor has
// taken up the gap, so it ends lash/2 behind the motor on the side it was approached from.
void SimMotor::apply_play() {
    const double h = 0.5 * spec_.lash;
    element_ = std::clamp(element_, pos_ - h, pos_ + h);
}

bool SimMotor::move(double target, double t) {
    advance(t);
    if (!(target >= llm && target <= hlm) || !std::isfinite(target)) {
        lvio_ = true;
        return false;
    }
    lvio_ = false;
    val_ = target;
    legs_.clear();
    const double delta = target - pos_;
    // The motor record's backlash take-out: a final approach of |BDST| in the direction of
    // BDST's sign, unless the move already goes that way by no more than |BDST|.
    if (bdst != 0.0 && !(delta * bdst > 0 && std::abs(delta) <= std::abs(bdst))) {
        legs_.push_back(make_leg(pos_, target - bdst, t));
        legs_.push_back(make_leg(target - bdst, target, t + legs_.back().duration));
    } else {
        legs_.push_back(make_leg(pos_, target, t));
    }
    moving_ = true;
    settling_ = false;
    if (stalled_) legs_.front().t0 = t;
    advance(t);
    return true;
}

void SimMotor::finish(double t) {
    legs_.clear();
    moving_ = false;
    settling_ = true;
    settle_until_ = t + spec_.settle;
}

void SimMotor::stop(double t) {
    advance(t);
    if (moving_) finish(t);
}

void SimMotor::set_stall(bool stalled, double t) {
    advance(t);
    stalled_ = stalled;
}

void SimMotor::set_limit_fault(int side) {
    const double margin = 0.02 * (spec_.limit_hi - spec_.limit_lo);
    high_switch_ = side > 0 ? pos_ : spec_.limit_hi + margin;
    low_switch_ = side < 0 ? pos_ : spec_.limit_lo - margin;
    hls_ = pos_ >= high_switch_;
    lls_ = pos_ <= low_switch_;
}

double SimMotor::done_time() const {
    if (!legs_.empty()) return legs_.back().t0 + legs_.back().duration + spec_.settle;
    if (settling_) return settle_until_;
    return now_;
}

void SimMotor::advance(double t) {
    if (t < now_) t = now_;
    const double dt = t - now_;
    now_ = t;
    if (moving_ && stalled_) {
        // A stalled motor makes no progress: its whole remaining profile slides in time.
        for (auto& l : legs_) l.t0 += dt;
    }
    while (moving_ && !legs_.empty()) {
        Leg& l = legs_.front();
        const double end = l.t0 + l.duration;
        const double p = leg_position(l, std::min(t, end));
        const int dir = l.to > l.from ? 1 : (l.to < l.from ? -1 : last_dir_);
        last_dir_ = dir;
        // A limit switch stops the motor where it trips.
        if (dir > 0 && p >= high_switch_) {
            pos_ = std::max(pos_, std::min(p, high_switch_));
            hls_ = true;
            apply_play();
            finish(t);
            break;
        }
        if (dir < 0 && p <= low_switch_) {
            pos_ = std::min(pos_, std::max(p, low_switch_));
            lls_ = true;
            apply_play();
            finish(t);
            break;
        }
        pos_ = p;
        apply_play();
        if (dir != 0) {
            if (pos_ < high_switch_) hls_ = false;
            if (pos_ > low_switch_) lls_ = false;
        }
        if (t < end) break;
        legs_.erase(legs_.begin());
        if (legs_.empty()) finish(end);
    }
    if (settling_ && t >= settle_until_) settling_ = false;
}

}  // namespace alignd::twin
