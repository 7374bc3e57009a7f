#include "twin/in_process.h"

namespace alignd::twin {

namespace {
CameraConfig seeded(CameraConfig c, std::uint64_t seed) {
    c.seed = seed;
    return c;
}
}  // namespace

InProcessTwin::InProcessTwin(const std::string& variant, std::uint64_t seed, CameraConfig camera,
                             double acquire_time)
    : variant_(make_variant(variant)),
      camera_(seeded(camera, seed)),
      rng_(seed),
      acquire_time_(acquire_time) {}

Measurement InProcessTwin::measure(const std::vector<double>& x) {
    const Beam beam = optics_.trace(variant_.to_error(x), true);
    const Frame frame = camera_.acquire(beam, optics_.design(), acquire_time_, rng_);
    const imaging::BeamStats s =
        analyzer_.analyze(imaging::view(frame.pixels.data(), frame.width, frame.height));
    Measurement m;
    m.valid = s.valid;
    if (!s.valid) m.reason = s.reasons();
    m.flux = s.flux;
    m.sigma_x = s.sigma_x;
    m.sigma_y = s.sigma_y;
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
