#include "twin/variant.h"

#include "core/error.h"

namespace alignd::twin {

namespace {

// The KB mirrors as installed: each motor's zero is off the optical design position by up to
// 0.05 (mrad or mm), the paper's 4-D misalignment, so no optimizer finds the optimum at the centre.
std::vector<DofSpec> kb_dofs(double half_range) {
    std::vector<DofSpec> d(4);
    d[0] = {"kbv_pitch", "mrad", "Vertical KB mirror pitch", Element::kbv, Axis::pitch, 1e-3, 0.031};
    d[1] = {"kbv_trans", "mm", "Vertical KB mirror translation", Element::kbv, Axis::trans, 1.0, -0.042};
    d[2] = {"kbh_pitch", "mrad", "Horizontal KB mirror pitch", Element::kbh, Axis::pitch, 1e-3, -0.024};
    d[3] = {"kbh_trans", "mm", "Horizontal KB mirror translation", Element::kbh, Axis::trans, 1.0, 0.037};
    for (auto& s : d) {
        s.search_lo = -half_range;
        s.search_hi = half_range;
        s.limit_lo = -1.0;
        s.limit_hi = 1.0;
        s.velo = 0.5;
        s.accl = 0.2;
        s.mres = 1e-4;
        s.rdbd = 2e-4;
        s.lash = 2e-3;
        s.settle = 0.1;
    }
    return d;
}

// The toroid; the search ranges are where the flux through the SSA falls to half its maximum when
// that one motor is misaligned (the paper's 8-D benchmark), from half_flux_bounds().
std::vector<DofSpec> toroid_dofs() {
    std::vector<DofSpec> d(4);
    d[0] = {"tor_pitch", "urad", "Toroidal mirror pitch", Element::toroid, Axis::pitch, 1e-6, 0.0};
    d[0].search_lo = -2.682, d[0].search_hi = 2.679, d[0].limit_lo = -50, d[0].limit_hi = 50;
    d[0].velo = 20, d[0].mres = 0.01, d[0].rdbd = 0.02, d[0].lash = 0.1;
    d[1] = {"tor_trans", "mm", "Toroidal mirror vertical translation", Element::toroid, Axis::trans,
            1.0,         0.0};
    d[1].search_lo = -0.0532, d[1].search_hi = 0.0539, d[1].limit_lo = -0.5, d[1].limit_hi = 0.5;
    d[1].velo = 0.2, d[1].mres = 1e-4, d[1].rdbd = 2e-4, d[1].lash = 1e-3;
    d[2] = {"tor_yaw", "mrad", "Toroidal mirror yaw", Element::toroid, Axis::yaw, 1e-3, 0.0};
    d[2].search_lo = -0.893, d[2].search_hi = 0.889, d[2].limit_lo = -5, d[2].limit_hi = 5;
    d[2].velo = 1.0, d[2].mres = 1e-3, d[2].rdbd = 2e-3, d[2].lash = 0.01;
    d[3] = {"tor_htrans", "mm", "Toroidal mirror horizontal translation", Element::toroid, Axis::htrans,
            1.0,          0.0};
    d[3].search_lo = -0.0528, d[3].search_hi = 0.0528, d[3].limit_lo = -0.5, d[3].limit_hi = 0.5;
    d[3].velo = 0.2, d[3].mres = 1e-4, d[3].rdbd = 2e-4, d[3].lash = 1e-3;
    for (auto& s : d) {
        s.accl = 0.2;
        s.settle = 0.2;
    }
    return d;
}

}  // namespace

OpticsError Variant::to_error(std::span<const double> x) const {
    if (x.size() != dofs.size())
        throw InvalidInput("twin " + name + ": expected " + std::to_string(dofs.size()) +
                           " DOF values, got " + std::to_string(x.size()));
    OpticsError e;
    for (std::size_t i = 0; i < dofs.size(); ++i) {
        const DofSpec& d = dofs[i];
        MirrorError& m = d.element == Element::toroid ? e.toroid : d.element == Element::kbv ? e.kbv : e.kbh;
        const double v = (x[i] - d.fiducial) * d.to_optics;
        switch (d.axis) {
            case Axis::pitch:
                m.pitch = v;
                break;
            case Axis::trans:
                m.trans = v;
                break;
            case Axis::yaw:
                m.yaw = v;
                break;
            case Axis::htrans:
                m.htrans = v;
                break;
        }
    }
    return e;
}

std::size_t Variant::index_of(std::string_view dof) const {
    for (std::size_t i = 0; i < dofs.size(); ++i)
        if (dofs[i].name == dof) return i;
    throw InvalidInput("twin " + name + ": no DOF named '" + std::string(dof) + "'");
}

std::vector<std::string> variant_names() {
    return {"kb4", "tes8"};
}

Variant make_variant(std::string_view name) {
    Variant v;
    v.name = std::string(name);
    if (name == "kb4") {
        v.description =
            "KB mirror pitch and translation, each misaligned by up to 0.05 (Morris et al., 4-D case)";
        v.dofs = kb_dofs(0.1);
        v.optimum = {0.06755, -0.01868, 0.06555, 0.07539};
        v.optimum_fitness = 13.939825;
    } else if (name == "tes8") {
        v.description =
            "Toroid pitch, translation, yaw, horizontal translation plus the KB mirrors (8-D case)";
        v.dofs = toroid_dofs();
        for (auto& d : kb_dofs(0.25)) v.dofs.push_back(d);
        v.optimum = {-2.682, 0.05322, 0.03526, -0.00177, 0.10726, 0.01091, 0.10972, 0.09563};
        v.optimum_fitness = 13.954210;
    } else {
        throw InvalidInput("twin: unknown variant '" + std::string(name) + "' (known: kb4, tes8)");
    }
    return v;
}

}  // namespace alignd::twin
