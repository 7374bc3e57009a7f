#include "twin/optics.h"

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/sampling/normal_base_samples.h"
#include "twin/radical_inverse.h"

namespace alignd::twin {

namespace {

// Reflection off a mirror in its tangential (deflecting) plane, in the unfolded frame of the
// design's outgoing axis. The mirror is a thin focusing element (an ideal ellipse at design)
// whose pole sits at the translation `trans`:
//   u_out = u - 2 trans,   u'_out = u' - (u - trans) / f - 2 pitch,
// where the focal length follows the local grazing angle at the footprint centre,
//   theta_c = theta0 + pitch - trans / (2 f0)     (footprint shift -trans/theta0 on radius 2 f0 / theta0),
//   f = f0 theta_c / theta0                       (f = R theta / 2 for a tangential profile).
// So a pitch error steers by twice the angle and moves the focus, and a translation moves the
// footprint along the mirror (s = (u - trans) / theta) and defocuses in the same combination
// pitch - trans / (2 f0): the degenerate direction the latent kernel is meant to find.
bool tangential(double& u, double& up, const MirrorError& e, const MirrorDesign& m, double& s) {
    const double theta = m.theta0 + e.pitch;
    s = (u - e.trans) / theta;
    if (std::abs(s) > 0.5 * m.length) return false;
    const double theta_c = m.theta0 + e.pitch - e.trans / (2.0 * m.f0);
    const double f = m.f0 * theta_c / m.theta0;
    up = up - (u - e.trans) / f - 2.0 * e.pitch;
    u = u - 2.0 * e.trans;
    return true;
}

void drift(std::array<double, 4>& r, double length) {
    r[0] += r[1] * length;
    r[2] += r[3] * length;
}

}  // namespace

// One implementation of Phi^-1 in the project: core's (Wichura's AS241, far inside Acklam's
// 1.2e-9 that the header promises); the twin only insists on an open interval.
double inverse_normal_cdf(double p) {
    if (!(p > 0.0 && p < 1.0)) throw InvalidInput("inverse_normal_cdf: p must lie in (0, 1)");
    return sampling::inverse_normal_cdf(p);
}

Optics::Optics(BeamlineDesign design, int n_rays) : design_(design) {
    if (n_rays < 16) throw InvalidInput("twin optics: at least 16 rays are needed");
    rays_.reserve(n_rays);
    const BeamlineDesign& d = design_;
    for (int i = 1; i <= n_rays; ++i) {
        const unsigned k = static_cast<unsigned>(i);
        rays_.push_back({d.sigma_x * inverse_normal_cdf(radical_inverse(k, 2)),
                         d.sigma_xp * inverse_normal_cdf(radical_inverse(k, 3)),
                         d.sigma_y * inverse_normal_cdf(radical_inverse(k, 5)),
                         d.sigma_yp * inverse_normal_cdf(radical_inverse(k, 7))});
    }
}

Beam Optics::trace(const OpticsError& e, bool keep_rays) const {
    const BeamlineDesign& d = design_;
    Beam beam;
    beam.ray_weight = d.source_rate / static_cast<double>(rays_.size());
    std::size_t n_ssa = 0, n_sample = 0;
    double sx = 0, sy = 0, sxx = 0, syy = 0;
    // The toroid's sagittal focal length falls as its grazing angle grows (f_s = R_s / (2 theta)).
    const MirrorDesign& tor = d.toroid;
    const double theta_c = tor.theta0 + e.toroid.pitch - e.toroid.trans / (2.0 * tor.f0);
    const double f_sag = tor.f0 * tor.theta0 / theta_c;
    for (auto r : rays_) {
        drift(r, tor.z);
        double s = 0.0;
        if (!tangential(r[2], r[3], e.toroid, tor, s)) continue;
        // Sagittal plane: the toroid's axis sits at htrans + yaw * s along the footprint; the yaw
        // also turns the reflected ray sideways by 2 yaw theta.
        const double x_axis = e.toroid.htrans + e.toroid.yaw * s;
        if (std::abs(r[0] - x_axis) > 0.5 * tor.width) continue;
        r[1] = r[1] - (r[0] - x_axis) / f_sag + 2.0 * e.toroid.yaw * theta_c;
        drift(r, d.z_ssa - tor.z);
        if (std::abs(r[0]) > d.ssa_half_x || std::abs(r[2]) > d.ssa_half_y) continue;
        ++n_ssa;
        drift(r, d.kbv.z - d.z_ssa);
        if (!tangential(r[2], r[3], e.kbv, d.kbv, s)) continue;
        if (std::abs(r[0]) > 0.5 * d.kbv.width) continue;
        drift(r, d.kbh.z - d.kbv.z);
        if (!tangential(r[0], r[1], e.kbh, d.kbh, s)) continue;
        if (std::abs(r[2]) > 0.5 * d.kbh.width) continue;
        drift(r, d.z_sample - d.kbh.z);
        ++n_sample;
        sx += r[0];
        sy += r[2];
        sxx += r[0] * r[0];
        syy += r[2] * r[2];
        if (keep_rays) beam.rays.push_back({r[0], r[2]});
    }
    const double n = static_cast<double>(rays_.size());
    beam.ssa_transmission = static_cast<double>(n_ssa) / n;
    beam.transmission = static_cast<double>(n_sample) / n;
    beam.flux = beam.transmission * d.source_rate;
    if (n_sample > 0) {
        const double m = static_cast<double>(n_sample);
        beam.cx = sx / m;
        beam.cy = sy / m;
        const double psf2 = d.psf_sigma * d.psf_sigma;
        beam.sigma_x = std::sqrt(std::max(0.0, sxx / m - beam.cx * beam.cx) + psf2);
        beam.sigma_y = std::sqrt(std::max(0.0, syy / m - beam.cy * beam.cy) + psf2);
    }
    return beam;
}

double log_power_density(const Beam& beam) {
    if (beam.flux <= 0.0) return -std::numeric_limits<double>::infinity();
    return std::log(beam.flux) - std::log(beam.sigma_x * 1e3) - std::log(beam.sigma_y * 1e3);
}

}  // namespace alignd::twin
