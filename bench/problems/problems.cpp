// The table of benchmark problems. Add a problem: one file with its factory, one line here.
#include <cmath>

#include "bench/problems/bench_problem.h"
#include "core/error.h"

namespace alignd::bench {

std::vector<double> BenchProblem::centre() const {
    std::vector<double> c;
    for (const auto& d : problem().dofs) c.push_back(0.5 * (d.lower + d.upper));
    return c;
}

double BenchProblem::normalized_gap(double best) const {
    const double f_centre = evaluate(centre(), 0).true_fitness;
    return (optimum() - best) / (optimum() - f_centre);
}

const std::vector<BenchProblemEntry>& bench_problems() {
    static const std::vector<BenchProblemEntry> table{
        {"himmelblau", [] { return make_himmelblau(); }}, {"branin", [] { return make_branin(); }},
        {"hartmann6", [] { return make_hartmann6(); }},   {"b4", [] { return make_b4(false); }},
        {"b4-noisy", [] { return make_b4(true); }},       {"b8", [] { return make_b8(false); }},
        {"b8-noisy", [] { return make_b8(true); }},
    };
    return table;
}

std::unique_ptr<BenchProblem> make_bench_problem(const std::string& name) {
    std::string known;
    for (const auto& e : bench_problems()) {
        if (e.name == name) return e.make();
        known += (known.empty() ? "" : ", ") + e.name;
    }
    throw InvalidInput("unknown benchmark problem '" + name + "' (known: " + known + ")");
}

}  // namespace alignd::bench
