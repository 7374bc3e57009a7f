// How the recorded optima and toroid bounds of twin/variant.cpp were found, so that anyone can
// re-derive them (`alignd-twin --derive-optimum kb4`) and tests can check the record.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "twin/optics.h"
#include "twin/variant.h"

namespace alignd::twin {

struct SearchOptions {
    int grid_points = 9;       // per DOF, for variants of at most 4 DOFs (a full grid)
    int quasi_random = 4096;   // Halton points in the box, for larger variants
    int starts = 4;            // best candidates refined by pattern search
    double final_step = 1e-4;  // pattern search stops below this fraction of each range
};

struct SearchResult {
    std::vector<double> x;  // EGU
    double fitness = 0.0;
    int evaluations = 0;
};

// Noise-free fitness (log power density) at DOF positions x (EGU).
double true_fitness(const Variant& v, const Optics& optics, const std::vector<double>& x);

// Dense search over the variant's search box: a full grid (or a Halton design) followed by a
// compass pattern search (step halving) from the best few candidates, clamped to the box.
SearchResult derive_optimum(const Variant& v, const Optics& optics, const SearchOptions& options = {});

// Compass pattern search from x0 inside the box (used by derive_optimum and by tests to check
// that no nearby point beats the record).
SearchResult pattern_search(const Variant& v, const Optics& optics, std::vector<double> x0,
                            double initial_step, double final_step);

// Where misaligning DOF `dof` alone (every element at its design position otherwise) makes the
// flux through the SSA fall to half its design value: (low, high) in EGU, by bisection inside the limits.
std::pair<double, double> half_flux_bounds(const Variant& v, const Optics& optics, std::size_t dof);

}  // namespace alignd::twin
