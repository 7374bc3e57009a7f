#include "twin/beamline.h"

#include "core/error.h"

namespace alignd::twin {

namespace {
CameraConfig seeded(CameraConfig c, std::uint64_t seed) {
    c.seed = seed;
    return c;
}
}  // namespace

Beamline::Beamline(BeamlineOptions o)
    : variant_(make_variant(o.variant)), camera_(seeded(o.camera, o.seed)), rng_(o.seed) {
    if (!o.start.empty() && o.start.size() != variant_.dim())
        throw InvalidInput("twin " + variant_.name + ": start position needs " +
                           std::to_string(variant_.dim()) + " values");
    for (std::size_t i = 0; i < variant_.dim(); ++i) {
        const double x = o.start.empty() ? 0.0 : o.start[i];
        const DofSpec& d = variant_.dofs[i];
        if (x < d.limit_lo || x > d.limit_hi)
            throw InvalidInput("twin " + variant_.name + ": start of " + d.name + " outside its limits");
        motors_.emplace_back(d, x);
    }
}

void Beamline::advance(double t) {
    for (auto& m : motors_) m.advance(t);
}

std::vector<double> Beamline::element_positions() const {
    std::vector<double> x;
    for (const auto& m : motors_) x.push_back(m.element());
    return x;
}

Beam Beamline::beam(bool keep_rays) const {
    return optics_.trace(variant_.to_error(element_positions()), keep_rays);
}

double Beamline::fitness() const {
    return log_power_density(beam());
}

Frame Beamline::acquire(double acquire_time) {
    FrameFault fault = camera_fault_;
    if (fault == FrameFault::none && dump_frames_ > 0) {
        --dump_frames_;
        fault = FrameFault::no_beam;
    }
    const bool need_rays = fault == FrameFault::none;
    return camera_.acquire(need_rays ? beam(true) : Beam{}, optics_.design(), acquire_time, rng_, fault);
}

}  // namespace alignd::twin
