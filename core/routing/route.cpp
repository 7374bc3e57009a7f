#include "core/routing/route.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include "core/error.h"

namespace alignd::routing {

namespace {
// cost(i, j) between points, and from the start (index n).
Eigen::MatrixXd cost_matrix(const Eigen::MatrixXd& points, const Eigen::VectorXd& start,
                            const MotionModel& motion) {
    const int n = static_cast<int>(points.rows());
    Eigen::MatrixXd c(n + 1, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            c(i, j) = i == j ? 0.0 : move_time(motion, points.row(i).transpose(), points.row(j).transpose());
    for (int j = 0; j < n; ++j) c(n, j) = move_time(motion, start, points.row(j).transpose());
    return c;
}

double order_cost(const Eigen::MatrixXd& c, const std::vector<int>& order) {
    const int n = static_cast<int>(order.size());
    if (n == 0) return 0.0;
    double t = c(n, order[0]);
    for (int k = 1; k < n; ++k) t += c(order[k - 1], order[k]);
    return t;
}
}  // namespace

std::vector<int> route_held_karp(const Eigen::MatrixXd& points, const Eigen::VectorXd& start,
                                 const MotionModel& motion) {
    const int n = static_cast<int>(points.rows());
    if (n > 20)
        throw InvalidInput("Held-Karp routing of " + std::to_string(n) + " points would not fit in memory");
    if (n <= 1) return std::vector<int>(n, 0);
    const Eigen::MatrixXd c = cost_matrix(points, start, motion);
    // best[S][j]: least time from the start through the set S of points, ending at j in S.
    const std::size_t full = std::size_t{1} << n;
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> best(full * n, inf);
    std::vector<int> parent(full * n, -1);
    for (int j = 0; j < n; ++j) best[(std::size_t{1} << j) * n + j] = c(n, j);
    for (std::size_t S = 1; S < full; ++S) {
        for (int j = 0; j < n; ++j) {
            if (!(S & (std::size_t{1} << j))) continue;
            const double here = best[S * n + j];
            if (here == inf) continue;
            for (int k = 0; k < n; ++k) {
                if (S & (std::size_t{1} << k)) continue;
                const std::size_t T = S | (std::size_t{1} << k);
                const double t = here + c(j, k);
                if (t < best[T * n + k]) {
                    best[T * n + k] = t;
                    parent[T * n + k] = j;
                }
            }
        }
    }
    int last = 0;
    for (int j = 1; j < n; ++j)
        if (best[(full - 1) * n + j] < best[(full - 1) * n + last]) last = j;
    std::vector<int> order;
    std::size_t S = full - 1;
    for (int j = last; j >= 0;) {
        order.push_back(j);
        const int p = parent[S * n + j];
        S &= ~(std::size_t{1} << j);
        j = p;
    }
    std::reverse(order.begin(), order.end());
    return order;
}

std::vector<int> route_two_opt(const Eigen::MatrixXd& points, const Eigen::VectorXd& start,
                               const MotionModel& motion) {
    const int n = static_cast<int>(points.rows());
    if (n <= 1) return std::vector<int>(n, 0);
    const Eigen::MatrixXd c = cost_matrix(points, start, motion);
    // Nearest neighbour from the start.
    std::vector<int> order;
    std::vector<bool> used(n, false);
    int here = n;
    for (int k = 0; k < n; ++k) {
        int next = -1;
        for (int j = 0; j < n; ++j)
            if (!used[j] && (next < 0 || c(here, j) < c(here, next))) next = j;
        used[next] = true;
        order.push_back(next);
        here = next;
    }
    // 2-opt: reverse order[i..j] while it shortens the path (the start stays fixed, the end is open).
    double total = order_cost(c, order);
    for (bool improved = true; improved;) {
        improved = false;
        for (int i = 0; i < n - 1; ++i)
            for (int j = i + 1; j < n; ++j) {
                std::vector<int> cand = order;
                std::reverse(cand.begin() + i, cand.begin() + j + 1);
                const double t = order_cost(c, cand);
                if (t < total - 1e-12) {
                    order = std::move(cand);
                    total = t;
                    improved = true;
                }
            }
    }
    return order;
}

std::vector<int> route(const Eigen::MatrixXd& points, const Eigen::VectorXd& start, const MotionModel& motion,
                       const RouteOptions& options) {
    if (points.cols() != motion.dim() || start.size() != motion.dim())
        throw InvalidInput("route: points of dimension " + std::to_string(points.cols()) + " for " +
                           std::to_string(motion.dim()) + " motors");
    return points.rows() <= options.exact_limit ? route_held_karp(points, start, motion)
                                                : route_two_opt(points, start, motion);
}

}  // namespace alignd::routing
