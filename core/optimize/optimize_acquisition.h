// Maximizing an acquisition over a box of the normalized domain, like BoTorch's optimize_acqf:
// score many raw quasi-random candidates, start NLopt L-BFGS (LD_LBFGS, bound-constrained, with the
// analytic or pathwise gradient) from the best few, keep the best result.
//
// Batches of q > 1 points come one of two ways (both tested): jointly, one q x d problem on a
// Monte-Carlo acquisition; or sequential greedy, q one-point problems where the acquisition of
// step k is built on models conditioned on fantasies at the k points already chosen.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "core/acquisition/acquisition.h"

namespace alignd::optimize {

// An axis-aligned box in the normalized domain (the search box, or a smaller one from a trust
// region or a max step per DOF).
struct Box {
    Eigen::VectorXd lower, upper;
    int dim() const { return static_cast<int>(lower.size()); }
    static Box unit(int dim) { return {Eigen::VectorXd::Zero(dim), Eigen::VectorXd::Ones(dim)}; }
    // Intersection; throws InvalidInput when empty.
    Box intersect(const Box& other) const;
    Eigen::MatrixXd clamp(const Eigen::MatrixXd& X) const;
};

struct OptimizeOptions {
    // Sobol candidate points; joint batches of q points use raw_candidates / q batches (at least
    // `restarts`), so the screening cost is the same number of posterior evaluations for every q.
    int raw_candidates = 1024;
    int restarts = 8;  // best raw candidates refined by L-BFGS
    // Successive halving of the restarts: every start runs `screen_evaluations` L-BFGS evaluations,
    // then only the best `finalists` continue up to max_evaluations in total. 0 disables it (every
    // start runs max_evaluations).
    int screen_evaluations = 15;
    int finalists = 2;
    int max_evaluations = 100;  // acquisition evaluations per L-BFGS run
    double ftol_rel = 1e-6;
    std::uint64_t seed = 0;
    // Extra candidate batches (each q x d, normalized, clamped into the box), e.g. around the
    // incumbent; scored with the raw candidates.
    std::vector<Eigen::MatrixXd> extra_candidates;
};

struct OptimizeResult {
    Eigen::MatrixXd X;   // q x d, inside the box
    double value = 0.0;  // acquisition value (joint: of the batch; sequential: of the first point)
    int evaluations = 0;
};

// Joint optimization of a q-point batch (q <= acquisition.max_batch()).
OptimizeResult optimize_joint(const acquisition::Acquisition& acquisition, int q, const Box& box,
                              const OptimizeOptions& options);

// Builds the acquisition for the next point given the points already chosen (0 x d at first).
using AcquisitionFactory =
    std::function<std::unique_ptr<acquisition::Acquisition>(const Eigen::MatrixXd& chosen)>;

OptimizeResult optimize_sequential(const AcquisitionFactory& factory, int q, const Box& box,
                                   const OptimizeOptions& options);

}  // namespace alignd::optimize
