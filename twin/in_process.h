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
    std::string reason;                         // why not valid (core imaging's labels)
    double flux = 0, sigma_x = 0, sigma_y = 0;  // counts and pixels, from the frame
    double true_fitness = 0;                    // noise-free log power density at x
};

class InProcessTwin {
public:
    InProcessTwin(const std::string& variant, std::uint64_t seed, CameraConfig camera = {320, 240, 16},
                  double acquire_time = 0.05);

    const Variant& variant() const { return variant_; }
    // One frame at DOF positions x (EGU; the elements sit exactly there), analysed.
    Measurement measure(const std::vector<double>& x);
    double true_fitness(const std::vector<double>& x) const;
    // optimum_fitness - true_fitness(x): 0 at the recorded optimum.
    double regret(const std::vector<double>& x) const;

private:
    Variant variant_;
    Optics optics_;
    CameraModel camera_;
    imaging::Analyzer analyzer_;
    std::mt19937_64 rng_;
    double acquire_time_;
};

}  // namespace alignd::twin
