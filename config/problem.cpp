#include "config/problem.h"

#include <cmath>
#include <limits>

namespace alignd::config {

Problem to_problem(const Beamline& b, const std::map<std::string, double>& speeds) {
    Problem p;
    for (const auto& d : b.dofs) {
        alignd::Dof x;
        x.name = d.name;
        x.lower = d.search.lo;
        x.upper = d.search.hi;
        x.active = d.active;
        x.group = d.group;
        if (auto it = speeds.find(d.name); it != speeds.end() && it->second > 0)
            x.speed = it->second;
        else
            x.speed = d.speed.value_or(1.0);
        x.settle = d.settle;
        p.dofs.push_back(std::move(x));
    }
    for (const auto& o : b.objectives) {
        if (o.target.kind == Target::Kind::none) continue;
        alignd::Objective x;
        x.name = o.name;
        x.transform = o.transform == Transform::log ? alignd::Transform::log : alignd::Transform::none;
        x.weight = o.weight;
        switch (o.target.kind) {
            case Target::Kind::maximize:
                x.target = alignd::Target::maximize;
                break;
            case Target::Kind::minimize:
                x.target = alignd::Target::minimize;
                break;
            default: {
                // core wants the bounds in transformed units (problem.h); the file gives raw ones.
                auto bound = [&](double v) {
                    if (x.transform == alignd::Transform::none) return v;
                    return v > 0 ? std::log(v) : -std::numeric_limits<double>::infinity();
                };
                x.target = alignd::Target::interval;
                x.lower = bound(o.target.interval.lo);
                x.upper = bound(o.target.interval.hi);
            }
        }
        p.objectives.push_back(std::move(x));
    }
    p.model_validity = b.validity.model;
    p.validate();
    return p;
}

AgentOptions to_agent_options(const Beamline& b, const std::vector<double>& current) {
    if (current.size() != b.dofs.size())
        throw InvalidInput("the starting position has " + std::to_string(current.size()) + " values for " +
                           std::to_string(b.dofs.size()) + " dofs");
    const AgentSettings& a = b.agent;
    AgentOptions o;
    o.initial_points = a.init_points;
    o.current_position_first = a.current_first;
    for (const auto& named : a.init_at) {
        std::vector<double> x = current;
        for (std::size_t i = 0; i < b.dofs.size(); ++i)
            if (auto it = named.find(b.dofs[i].name); it != named.end()) x[i] = it->second;
        o.operator_points.push_back(std::move(x));
    }
    const std::map<std::string, AcquisitionKind> kinds{{"ei", AcquisitionKind::expected_improvement},
                                                       {"logei", AcquisitionKind::log_expected_improvement},
                                                       {"pi", AcquisitionKind::probability_of_improvement},
                                                       {"ucb", AcquisitionKind::upper_confidence_bound},
                                                       {"em", AcquisitionKind::expected_mean}};
    o.acquisition = kinds.at(a.acquisition);
    o.batch_strategy = a.batch_strategy == "sequential_greedy"  ? BatchStrategy::sequential_greedy
                       : a.batch_strategy == "kriging_believer" ? BatchStrategy::kriging_believer
                                                                : BatchStrategy::joint;
    o.ucb_beta = a.beta;
    o.kernel = a.kernel == "ard"         ? KernelTransform::ard
               : a.kernel == "isotropic" ? KernelTransform::isotropic
                                         : KernelTransform::latent;
    o.kernel_selection = a.kernel_selection;
    o.route = a.route;
    o.cost_aware = a.cost_aware;
    o.trust_region = a.trust_region;
    o.refit_every = a.refit_every;
    o.fit_restarts = a.fit_restarts;
    o.raw_candidates = a.raw_candidates;
    o.restarts = a.acquisition_restarts;
    bool any_step = false;
    for (const auto& d : b.dofs) any_step = any_step || d.max_step.has_value();
    if (any_step) {
        for (const auto& d : b.dofs) o.max_step.push_back(d.max_step.value_or(d.search.hi - d.search.lo));
    }
    o.stop.max_evaluations = a.max_evaluations;
    o.stop.wall_clock_s = a.wall_clock;
    o.stop.plateau_batches = a.plateau_batches;
    o.stop.plateau_tolerance = a.plateau_tolerance;
    o.stop.exhausted_batches = a.exhausted_batches;
    o.stop.exhausted_fraction = a.exhausted_fraction;
    o.seed = a.seed;
    return o;
}

Observation to_observation(const Beamline& b, const std::map<std::string, double>& readbacks,
                           const Assessment& assessment) {
    Observation obs;
    for (const auto& d : b.dofs) {
        auto it = readbacks.find(d.name);
        if (it == readbacks.end())
            throw InvalidInput("the measurement gives no position for dof '" + d.name + "'");
        obs.x.push_back(it->second);
    }
    for (const auto& [name, value] : readbacks)
        if (!b.dof(name)) throw InvalidInput("'" + name + "' is not a dof of this configuration");
    for (const auto& o : b.objectives)
        if (o.target.kind != Target::Kind::none) obs.outputs[o.name] = assessment.values.at(o.name);
    obs.valid = assessment.valid;
    obs.reason = assessment.reason;
    return obs;
}

std::vector<double> search_centre(const Beamline& b) {
    std::vector<double> x;
    for (const auto& d : b.dofs) x.push_back(0.5 * (d.search.lo + d.search.hi));
    return x;
}

}  // namespace alignd::config
