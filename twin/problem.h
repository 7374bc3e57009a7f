// A twin variant as core's alignment Problem: its DOFs with search bounds, motor dynamics and
// latent coupling groups, and the paper's composite objectives (log flux up, log sigma_x and
// log sigma_y down: Eq. 12 of Morris et al. as an affine fitness). For benchmarks and demos.
#pragma once

#include "core/agent/problem.h"
#include "twin/variant.h"

namespace alignd::twin {

// Coupled pairs share a group: "kbv", "kbh", and for the toroid "tor_v" (pitch, trans) and
// "tor_h" (yaw, htrans).
Problem make_problem(const Variant& variant);

}  // namespace alignd::twin
