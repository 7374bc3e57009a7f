// The twin as a benchmark objective, without EPICS: DOF positions in, the camera frame analysed by
// core imaging out, plus the noise-free truth for regret. Used by bench/problems/twin_*.cpp.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/imaging/analyzer.h"
#include "twin/camera.h"
#include "twin/optics.h"
#include "twin/variant.h"

namespace alignd::twin {

struct Measurement {
    bool valid = false;
    std::string reason;  // why not valid (core imaging's labels)
    // From the frame, in the model's units (photons/s, um) so that the camera's fitness and the
    // true one agree up to noise and pixel integration.
    double flux = 0, sigma_x = 0, sigma_y = 0;
    double fitness = 0;       // ln flux - ln sigma_x - ln sigma_y from the frame (NaN when invalid)
    double true_fitness = 0;  // noise-free log power density at x
};

class InProcessTwin {
public:
    // `seed` places the hot pixels; each measurement's noise has its own seed.
    InProcessTwin(const std::string& variant, std::uint64_t seed, CameraConfig camera = {320, 240, 16},
                  double acquire_time = 0.05);

    const Variant& variant() const { return variant_; }
    // One frame at DOF positions x (EGU; the elements sit exactly there), analysed by core imaging
    // with default options. Thread-safe; deterministic for a given noise_seed.
    Measurement measure(const std::vector<double>& x, std::uint64_t noise_seed) const;
    double true_fitness(const std::vector<double>& x) const;
    // optimum_fitness - true_fitness(x): 0 at the recorded optimum.
    double regret(const std::vector<double>& x) const;

private:
    Variant variant_;
    Optics optics_;
    CameraModel camera_;
    double acquire_time_;
};

}  // namespace alignd::twin
