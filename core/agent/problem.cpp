#include "core/agent/problem.h"

#include <cmath>
#include <set>

#include "core/error.h"

namespace alignd {

int Problem::num_active() const {
    int n = 0;
    for (const auto& d : dofs) n += d.active ? 1 : 0;
    return n;
}

std::vector<int> Problem::active_indices() const {
    std::vector<int> idx;
    for (int i = 0; i < num_dofs(); ++i)
        if (dofs[i].active) idx.push_back(i);
    return idx;
}

int Problem::dof_index(const std::string& name) const {
    for (int i = 0; i < num_dofs(); ++i)
        if (dofs[i].name == name) return i;
    throw InvalidInput("no DOF named '" + name + "'");
}

int Problem::objective_index(const std::string& name) const {
    for (int i = 0; i < static_cast<int>(objectives.size()); ++i)
        if (objectives[i].name == name) return i;
    throw InvalidInput("no objective named '" + name + "'");
}

void Problem::validate() const {
    if (dofs.empty()) throw InvalidInput("problem has no DOFs");
    std::set<std::string> names;
    for (const auto& d : dofs) {
        if (d.name.empty()) throw InvalidInput("a DOF has an empty name");
        if (!names.insert(d.name).second) throw InvalidInput("DOF '" + d.name + "' is declared twice");
        if (!std::isfinite(d.lower) || !std::isfinite(d.upper) || !(d.lower < d.upper))
            throw InvalidInput("DOF '" + d.name + "': search bounds must be finite with lower < upper");
        if (!(d.speed > 0.0)) throw InvalidInput("DOF '" + d.name + "': speed must be positive");
        if (d.acceleration < 0.0 || d.settle < 0.0)
            throw InvalidInput("DOF '" + d.name + "': acceleration and settle must be non-negative");
    }
    if (num_active() == 0) throw InvalidInput("problem has no active DOF");
    if (objectives.empty()) throw InvalidInput("problem has no objectives");
    std::set<std::string> onames;
    int fitness_terms = 0;
    for (const auto& o : objectives) {
        if (o.name.empty()) throw InvalidInput("an objective has an empty name");
        if (!onames.insert(o.name).second) throw InvalidInput("objective '" + o.name + "' is declared twice");
        if (!std::isfinite(o.weight)) throw InvalidInput("objective '" + o.name + "': weight is not finite");
        if (o.is_constraint()) {
            if (!(o.lower < o.upper) || std::isnan(o.lower) || std::isnan(o.upper))
                throw InvalidInput("objective '" + o.name + "': interval needs lower < upper");
        } else {
            ++fitness_terms;
        }
    }
    if (fitness_terms == 0) throw InvalidInput("problem has only constraints, no objective to optimize");
    if (fitness && (!fitness->value || !fitness->gradient))
        throw InvalidInput("custom fitness needs both a value and a gradient function");
}

double apply_transform(Transform t, double raw) {
    switch (t) {
        case Transform::none:
            return raw;
        case Transform::log:
            return raw > 0.0 ? std::log(raw) : std::numeric_limits<double>::quiet_NaN();
    }
    return raw;
}

}  // namespace alignd
