// From the beamline definition to core's optimization problem: the one place where YAML names
// meet core/agent's types.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "config/beamline.h"
#include "core/agent/agent.h"
#include "core/agent/problem.h"

namespace alignd::config {

// DOFs (search bounds, activity, latent group, speed, settle) and the objectives with a target.
// Interval targets become core's outcome constraints, their bounds moved to transformed units
// (log of a non-positive bound is -infinity). Constraint-only objectives stay in config (assess()).
// `speeds` (units/s, e.g. read from each motor's VELO) override a DOF's `speed:`; a DOF with
// neither gets 1 unit/s.
Problem to_problem(const Beamline& b, const std::map<std::string, double>& speeds = {});

// The agent's options. `current` is the starting position (ordered like b.dofs), which fills
// the inactive DOFs of the operator's initial points.
AgentOptions to_agent_options(const Beamline& b, const std::vector<double>& current);

// The observation for core: x ordered like b.dofs from `readbacks`, outputs keyed by the
// Problem's objective names from `assessment`. Throws InvalidInput naming a missing DOF.
Observation to_observation(const Beamline& b, const std::map<std::string, double>& readbacks,
                           const Assessment& assessment);

// The middle of each DOF's search range, the starting position when nothing better is known.
std::vector<double> search_centre(const Beamline& b);

}  // namespace alignd::config
