#include "twin/in_process.h"

#include <cmath>

namespace alignd::twin {

namespace {
CameraConfig seeded(CameraConfig c, std::uint64_t seed) {
    c.seed = seed;
    return c;
}
}  // namespace

InProcessTwin::InProcessTwin(const std::string& variant, std::uint64_t seed, CameraConfig camera,
                             double acquire_time)
    : variant_(make_variant(variant)), camera_(seeded(camera, seed)), acquire_time_(acquire_time) {}

Measurement InProcessTwin::measure(const std::vector<double>& x, std::uint64_t noise_seed) const {
    const Beam beam = optics_.trace(variant_.to_error(x), true);
    std::mt19937_64 rng(noise_seed);
    const Frame frame = camera_.acquire(beam, optics_.design(), acquire_time_, rng);
    const imaging::BeamStats s =
        imaging::analyze(imaging::view(frame.pixels.data(), frame.width, frame.height));
    Measurement m;
    m.valid = s.valid && s.flux > 0 && s.sigma_x > 0 && s.sigma_y > 0;
    if (!m.valid) m.reason = s.valid ? "no signal" : s.reasons();
    const double um_per_px = camera_.pixel_size() * 1e3;
    m.flux = s.flux / (camera_.gain() * acquire_time_);
    m.sigma_x = s.sigma_x * um_per_px;
    m.sigma_y = s.sigma_y * um_per_px;
    m.fitness = m.valid ? std::log(m.flux) - std::log(m.sigma_x) - std::log(m.sigma_y) : std::nan("");
    m.true_fitness = log_power_density(beam);
    return m;
}

double InProcessTwin::true_fitness(const std::vector<double>& x) const {
    return log_power_density(optics_.trace(variant_.to_error(x)));
}

double InProcessTwin::regret(const std::vector<double>& x) const {
    return variant_.optimum_fitness - true_fitness(x);
}

}  // namespace alignd::twin
