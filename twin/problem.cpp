#include "twin/problem.h"

namespace alignd::twin {

namespace {
std::string group_of(const DofSpec& d) {
    switch (d.element) {
        case Element::kbv:
            return "kbv";
        case Element::kbh:
            return "kbh";
        case Element::toroid:
            return d.axis == Axis::pitch || d.axis == Axis::trans ? "tor_v" : "tor_h";
    }
    return {};
}
}  // namespace

Problem make_problem(const Variant& variant) {
    Problem p;
    for (const DofSpec& d : variant.dofs) {
        Dof dof;
        dof.name = d.name;
        dof.lower = d.search_lo;
        dof.upper = d.search_hi;
        dof.group = group_of(d);
        dof.speed = d.velo;
        dof.acceleration = d.accl > 0 ? d.velo / d.accl : 0.0;
        dof.settle = d.settle;
        p.dofs.push_back(dof);
    }
    p.objectives = {{"flux", Transform::log, Target::maximize},
                    {"sigma_x", Transform::log, Target::minimize},
                    {"sigma_y", Transform::log, Target::minimize}};
    p.model_validity = true;
    p.validate();
    return p;
}

}  // namespace alignd::twin
