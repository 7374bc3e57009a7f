// The twin's optics: ray transfer through a TES-like beamline, both planes, with aperture clipping.
// Pure C++ (no EPICS): source -> toroidal mirror -> secondary source aperture (SSA) -> vertical KB
// -> horizontal KB -> sample camera. Lengths in mm, angles in rad.
#pragma once

#include <array>
#include <vector>

namespace alignd::twin {

// A mirror's misalignment from its design position, in the optics' own units (rad, mm).
struct MirrorError {
    double pitch = 0.0;   // rad, about the mirror centre; grazing angle becomes theta0 + pitch
    double trans = 0.0;   // mm along the surface normal, into the beam
    double yaw = 0.0;     // rad, about the surface normal (toroid only)
    double htrans = 0.0;  // mm, transverse across the mirror's width (toroid only)
};

struct OpticsError {
    MirrorError toroid;
    MirrorError kbv;
    MirrorError kbh;
};

// One focusing mirror of the design: where it sits, how long and wide it is, what it focuses.
struct MirrorDesign {
    double z = 0.0;       // mm from the source, mirror centre
    double theta0 = 0.0;  // design grazing angle, rad
    double f0 = 0.0;      // design focal length p q / (p + q), mm
    double length = 0.0;  // mm along the beam
    double width = 0.0;   // mm across the beam
};

struct BeamlineDesign {
    // Bending-magnet-like source, Gaussian in (x, x', y, y').
    double sigma_x = 0.120, sigma_xp = 0.080e-3, sigma_y = 0.030, sigma_yp = 0.040e-3;
    double source_rate = 4.0e7;  // photons/s entering the beamline
    MirrorDesign toroid{10000.0, 5.0e-3, 10000.0 * 5000.0 / 15000.0, 1000.0, 30.0};
    double z_ssa = 15000.0, ssa_half_x = 0.050, ssa_half_y = 0.025;  // mm
    MirrorDesign kbv{17000.0, 3.0e-3, 2000.0 * 500.0 / 2500.0, 200.0, 30.0};
    MirrorDesign kbh{17250.0, 3.0e-3, 2250.0 * 250.0 / 2500.0, 260.0, 30.0};
    double z_sample = 17500.0;
    double psf_sigma = 2.0e-3;  // mm, the camera's own resolution added in quadrature
};

// The beam at the sample plane: rays that survived every aperture, and their moments.
struct Beam {
    double transmission = 0.0;                // fraction of source rays reaching the sample
    double ssa_transmission = 0.0;            // fraction passing the toroid and the SSA
    double flux = 0.0;                        // photons/s at the sample
    double cx = 0.0, cy = 0.0;                // mm, centroid (0 on the design axis)
    double sigma_x = 0.0, sigma_y = 0.0;      // mm, rms size including the camera PSF
    std::vector<std::array<double, 2>> rays;  // (x, y) mm of surviving rays (when requested)
    double ray_weight = 0.0;                  // photons/s carried by one ray
};

// A fixed quasi-random (Halton, bases 2 3 5 7, through the inverse normal CDF) ray bundle, so
// that the model is deterministic and smooth in the alignment parameters.
class Optics {
public:
    explicit Optics(BeamlineDesign design = {}, int n_rays = 16384);

    // Traces every ray; keeps the sample-plane positions when keep_rays is true.
    Beam trace(const OpticsError& error, bool keep_rays = false) const;
    const BeamlineDesign& design() const { return design_; }
    int n_rays() const { return static_cast<int>(rays_.size()); }

private:
    BeamlineDesign design_;
    std::vector<std::array<double, 4>> rays_;  // x, x', y, y' at the source
};

// The fitness the paper maximizes (Eq. 12 of Morris et al.): log power density
// ln(flux / (photons/s)) - ln(sigma_x / um) - ln(sigma_y / um). -inf-like (-50) without beam.
double log_power_density(const Beam& beam);

// Inverse of the standard normal CDF: core's sampling::inverse_normal_cdf, with p outside (0, 1)
// rejected (InvalidInput) rather than mapped to +-inf, since a twin ray must stay finite.
double inverse_normal_cdf(double p);

}  // namespace alignd::twin
