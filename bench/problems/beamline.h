// The beamline-like composite functions B4 and B8 of functions.md: m mirror pitch/translation
// pairs, each with a steering combination (costs flux) and a focusing one (costs spot size),
// rotated against the motor axes. Three outputs (flux, sigma_x, sigma_y); fitness log power
// density log flux - log sigma_x - log sigma_y, maximum 2 log 20 at x = c.
#pragma once

#include "bench/problems/bench_problem.h"

namespace alignd::bench {

class BeamlineProblem : public BenchProblem {
public:
    BeamlineProblem(int pairs, bool noisy);
    std::string name() const override;
    Problem problem() const override;
    double optimum() const override;
    BenchEvaluation evaluate(const std::vector<double>& x, std::uint64_t noise_seed) const override;

private:
    int m_;
    bool noisy_;
};

}  // namespace alignd::bench
