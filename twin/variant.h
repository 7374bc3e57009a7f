// The twin's beamline variants: which motors exist, their units, bounds, dynamics, and where the
// true optimum lies. The DOF names are a contract with config/examples/twin-*.yaml (docs/twin.md).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "twin/optics.h"

namespace alignd::twin {

// Which optical parameter a DOF drives.
enum class Axis { pitch, trans, yaw, htrans };
enum class Element { toroid, kbv, kbh };

struct DofSpec {
    std::string name, egu, desc;
    Element element = Element::kbv;
    Axis axis = Axis::pitch;
    double to_optics = 1.0;                   // optics unit (rad or mm) per EGU
    double fiducial = 0.0;                    // EGU reading at which the element sits at its design position
    double search_lo = 0.0, search_hi = 0.0;  // where an optimizer may look (EGU)
    double limit_lo = 0.0, limit_hi = 0.0;    // soft limits HLM/LLM; the limit switches sit just beyond
    // Motor dynamics (motor-record fields), EGU and seconds.
    double velo = 1.0, accl = 0.2, mres = 1e-4, rdbd = 2e-4;
    double lash = 0.0;    // mechanical play: the element lags the motor by lash/2 against the motion
    double settle = 0.1;  // s after the last step before DMOV goes to 1
};

struct Variant {
    std::string name, description;
    std::vector<DofSpec> dofs;
    // The true optimum (element positions, EGU) and its noise-free fitness, found by
    // derive_optimum() (twin/optimum_search.h; `alignd-twin --derive-optimum <variant>`).
    std::vector<double> optimum;
    double optimum_fitness = 0.0;

    std::size_t dim() const { return dofs.size(); }
    // Element misalignments for DOF positions x (EGU, in the order of `dofs`). Elements without a
    // DOF stay at their design positions.
    OpticsError to_error(std::span<const double> x) const;
    std::size_t index_of(std::string_view dof) const;  // throws InvalidInput for an unknown name
};

std::vector<std::string> variant_names();
// "kb4" or "tes8"; throws InvalidInput naming the known variants otherwise.
Variant make_variant(std::string_view name);

}  // namespace alignd::twin
