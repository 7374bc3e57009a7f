// The digital twin as a BenchProblem: twin-kb4 and twin-tes8 (bench/problems/twin_*.cpp).
#pragma once

#include <string>

#include "bench/problems/bench_problem.h"
#include "twin/in_process.h"

namespace alignd::bench {

class TwinProblem : public BenchProblem {
public:
    explicit TwinProblem(const std::string& variant);
    std::string name() const override { return "twin-" + twin_.variant().name; }
    Problem problem() const override;
    double optimum() const override { return twin_.variant().optimum_fitness; }
    BenchEvaluation evaluate(const std::vector<double>& x, std::uint64_t noise_seed) const override;

private:
    twin::InProcessTwin twin_;
};

}  // namespace alignd::bench
