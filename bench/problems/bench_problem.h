// A benchmark problem for `alignd-bench align`: a Problem for the agent (composite outputs), the
// known maximum of its fitness, and an evaluation of a point. All problems are maximized, exactly as
// ../shared/bench/functions.md defines them. A new problem is one file defining a factory and one
// line in the table of problems.cpp.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/agent/problem.h"

namespace alignd::bench {

struct BenchEvaluation {
    std::map<std::string, double> outputs;  // raw outputs by objective name (empty when invalid)
    bool valid = true;
    std::string reason;
    double fitness = 0.0;       // the fitness the optimizer sees (noisy for noisy variants); NaN if invalid
    double true_fitness = 0.0;  // noise-free fitness, what the benchmark scores; NaN if invalid
};

class BenchProblem {
public:
    virtual ~BenchProblem() = default;
    virtual std::string name() const = 0;
    // DOFs (with search bounds) and the composite objectives.
    virtual Problem problem() const = 0;
    // The known maximum f* of the fitness.
    virtual double optimum() const = 0;
    // Evaluates x (DOF units); `noise_seed` seeds this evaluation's noise (ignored when noise-free).
    virtual BenchEvaluation evaluate(const std::vector<double>& x, std::uint64_t noise_seed) const = 0;

    // The centre of the search box: the starting position, and the reference of the normalized gap
    // (f* - best) / (f* - f(centre)).
    std::vector<double> centre() const;
    double normalized_gap(double best) const;
};

struct BenchProblemEntry {
    std::string name;
    std::function<std::unique_ptr<BenchProblem>()> make;
};

// Every benchmark problem, in reporting order.
const std::vector<BenchProblemEntry>& bench_problems();
// The entry of that name; throws alignd::InvalidInput listing the known names otherwise.
std::unique_ptr<BenchProblem> make_bench_problem(const std::string& name);

// Factories, one per file.
std::unique_ptr<BenchProblem> make_himmelblau();
std::unique_ptr<BenchProblem> make_branin();
std::unique_ptr<BenchProblem> make_hartmann6();
std::unique_ptr<BenchProblem> make_b4(bool noisy);
std::unique_ptr<BenchProblem> make_b8(bool noisy);

}  // namespace alignd::bench
