// How long a move between two positions takes when every motor moves at once (paper section 4.3):
// each motor follows a trapezoidal velocity profile (accelerate, cruise at its speed, decelerate),
// the move lasts as long as its slowest motor, then the motors settle.
#pragma once

#include <Eigen/Dense>

namespace alignd::routing {

struct MotionModel {
    Eigen::VectorXd speed;         // EGU / s, > 0
    Eigen::VectorXd acceleration;  // EGU / s^2; 0 = instantaneous acceleration
    Eigen::VectorXd settle;        // s after a move of that motor
    int dim() const { return static_cast<int>(speed.size()); }
    // Same speed, acceleration and settle for every motor.
    static MotionModel uniform(int dim, double speed, double acceleration = 0.0, double settle = 0.0);
};

// Time of one motor's move over distance D >= 0: D / v + v / a when it reaches cruise speed
// (D >= v^2 / a), 2 sqrt(D / a) when it does not; D / v without acceleration limit. dt/dD when
// the pointer is not null.
double axis_move_time(double distance, double speed, double acceleration, double* dt_ddistance = nullptr);

// max over moving motors of axis_move_time + max over moving motors of settle; 0 when nothing moves.
double move_time(const MotionModel& motion, const Eigen::VectorXd& from, const Eigen::VectorXd& to);

// Total time of visiting the rows of `points` in `order`, starting at `start` (no return).
double path_time(const MotionModel& motion, const Eigen::VectorXd& start, const Eigen::MatrixXd& points,
                 const std::vector<int>& order);

}  // namespace alignd::routing
