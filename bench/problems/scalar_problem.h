// Shared shape of the standard test functions: one output "f" to maximize, no noise.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bench/problems/bench_problem.h"

namespace alignd::bench {

class ScalarProblem : public BenchProblem {
public:
    ScalarProblem(std::string name, std::vector<Dof> dofs, double optimum,
                  std::function<double(const std::vector<double>&)> f)
        : name_(std::move(name)), dofs_(std::move(dofs)), optimum_(optimum), f_(std::move(f)) {}
    std::string name() const override { return name_; }
    Problem problem() const override {
        Problem p;
        p.dofs = dofs_;
        Objective o;
        o.name = "f";
        p.objectives = {o};
        p.model_validity = false;
        return p;
    }
    double optimum() const override { return optimum_; }
    BenchEvaluation evaluate(const std::vector<double>& x, std::uint64_t) const override {
        BenchEvaluation e;
        e.fitness = e.true_fitness = f_(x);
        e.outputs["f"] = e.fitness;
        return e;
    }

    static Dof dof(std::string name, double lower, double upper) {
        Dof d;
        d.name = std::move(name);
        d.lower = lower;
        d.upper = upper;
        return d;
    }

private:
    std::string name_;
    std::vector<Dof> dofs_;
    double optimum_;
    std::function<double(const std::vector<double>&)> f_;
};

}  // namespace alignd::bench
