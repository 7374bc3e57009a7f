#include "bench/problems/twin_problem.h"

#include <cmath>

#include "twin/problem.h"

namespace alignd::bench {

// A 320x240 16-bit camera (2.5 um pixels): the beam at focus spans a few pixels.
TwinProblem::TwinProblem(const std::string& variant) : twin_(variant, 1, twin::CameraConfig{320, 240, 16}) {}

Problem TwinProblem::problem() const {
    return twin::make_problem(twin_.variant());
}

BenchEvaluation TwinProblem::evaluate(const std::vector<double>& x, std::uint64_t noise_seed) const {
    const twin::Measurement m = twin_.measure(x, noise_seed);
    BenchEvaluation e;
    e.valid = m.valid;
    e.reason = m.reason;
    if (m.valid) e.outputs = {{"flux", m.flux}, {"sigma_x", m.sigma_x}, {"sigma_y", m.sigma_y}};
    e.fitness = m.valid ? m.fitness : std::nan("");
    // The score counts where the optics really are, whatever the camera saw.
    e.true_fitness = std::isfinite(m.true_fitness) ? m.true_fitness : std::nan("");
    return e;
}

}  // namespace alignd::bench
