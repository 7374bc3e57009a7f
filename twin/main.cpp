// alignd-twin: the simulated beamline. `--derive-optimum <variant>` re-runs the dense search that
// produced the optimum recorded in twin/variant.cpp.
#include <cstdio>
#include <iostream>
#include <string>

#include "core/error.h"
#include "twin/optimum_search.h"

int main(int argc, char** argv) {
    using namespace alignd::twin;
    try {
        if (argc == 3 && std::string(argv[1]) == "--derive-optimum") {
            const Variant v = make_variant(argv[2]);
            const Optics optics;
            SearchOptions options;
            options.starts = 8;
            options.final_step = 1e-5;
            const SearchResult r = derive_optimum(v, optics, options);
            std::printf("variant=%s fitness=%.6f evaluations=%d\n", v.name.c_str(), r.fitness, r.evaluations);
            for (std::size_t i = 0; i < v.dim(); ++i)
                std::printf("  %-11s %.5f %s\n", v.dofs[i].name.c_str(), r.x[i], v.dofs[i].egu.c_str());
            for (std::size_t i = 0; i < v.dim(); ++i) {
                if (v.dofs[i].element != Element::toroid) continue;
                const auto [lo, hi] = half_flux_bounds(v, optics, i);
                std::printf("  half SSA flux %-11s [%.5f, %.5f] %s\n", v.dofs[i].name.c_str(), lo, hi,
                            v.dofs[i].egu.c_str());
            }
            return 0;
        }
    } catch (const alignd::Error& e) {
        std::cerr << "alignd-twin: " << e.what() << "\n";
        return 2;
    }
    std::cerr << "usage: alignd-twin --derive-optimum kb4|tes8\n"
                 "(the Channel Access front end is not built yet)\n";
    return 2;
}
