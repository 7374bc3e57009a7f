#include "core/routing/move_time.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace alignd::routing {

MotionModel MotionModel::uniform(int dim, double speed, double acceleration, double settle) {
    return {Eigen::VectorXd::Constant(dim, speed), Eigen::VectorXd::Constant(dim, acceleration),
            Eigen::VectorXd::Constant(dim, settle)};
}

double axis_move_time(double distance, double speed, double acceleration, double* dt_ddistance) {
    if (acceleration <= 0.0) {
        if (dt_ddistance) *dt_ddistance = 1.0 / speed;
        return distance / speed;
    }
    if (distance >= speed * speed / acceleration) {
        if (dt_ddistance) *dt_ddistance = 1.0 / speed;
        return distance / speed + speed / acceleration;
    }
    // Triangular profile: accelerate over D/2, decelerate over D/2.
    const double t = 2.0 * std::sqrt(distance / acceleration);
    if (dt_ddistance) *dt_ddistance = distance > 0.0 ? 1.0 / std::sqrt(distance * acceleration) : 0.0;
    return t;
}

double move_time(const MotionModel& motion, const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    const int d = motion.dim();
    if (from.size() != d || to.size() != d)
        throw InvalidInput("move_time: positions of size " + std::to_string(from.size()) + " and " +
                           std::to_string(to.size()) + " for a motion model of " + std::to_string(d) +
                           " motors");
    double travel = 0.0, settle = 0.0;
    for (int i = 0; i < d; ++i) {
        const double D = std::abs(to(i) - from(i));
        if (D == 0.0) continue;
        travel = std::max(travel, axis_move_time(D, motion.speed(i), motion.acceleration(i)));
        settle = std::max(settle, motion.settle(i));
    }
    return travel + settle;
}

double path_time(const MotionModel& motion, const Eigen::VectorXd& start, const Eigen::MatrixXd& points,
                 const std::vector<int>& order) {
    double t = 0.0;
    Eigen::VectorXd here = start;
    for (int i : order) {
        const Eigen::VectorXd next = points.row(i).transpose();
        t += move_time(motion, here, next);
        here = next;
    }
    return t;
}

}  // namespace alignd::routing
