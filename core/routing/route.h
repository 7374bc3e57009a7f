// Ordering a batch of points for least total travel time from the current position (an open
// travelling-salesman path under move_time): exact by Held-Karp dynamic programming up to
// RouteOptions::exact_limit points (O(2^n n^2)), nearest-neighbour plus 2-opt beyond.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "core/routing/move_time.h"

namespace alignd::routing {

struct RouteOptions {
    int exact_limit = 12;
};

// A permutation of 0 .. points.rows()-1: the visiting order.
std::vector<int> route(const Eigen::MatrixXd& points, const Eigen::VectorXd& start, const MotionModel& motion,
                       const RouteOptions& options = {});

// The two solvers, exposed for tests and benchmarks.
std::vector<int> route_held_karp(const Eigen::MatrixXd& points, const Eigen::VectorXd& start,
                                 const MotionModel& motion);
std::vector<int> route_two_opt(const Eigen::MatrixXd& points, const Eigen::VectorXd& start,
                               const MotionModel& motion);

}  // namespace alignd::routing
