#include "bench/problems/beamline.h"

#include <cmath>
#include <random>

namespace alignd::bench {

BeamlineProblem::BeamlineProblem(int pairs, bool noisy) : m_(pairs), noisy_(noisy) {}

std::string BeamlineProblem::name() const {
    return "b" + std::to_string(2 * m_) + (noisy_ ? "-noisy" : "");
}

Problem BeamlineProblem::problem() const {
    Problem p;
    for (int j = 0; j < 2 * m_; ++j) {
        Dof d;
        d.name = (j % 2 == 0 ? "pitch" : "trans") + std::to_string(j / 2);
        d.lower = -1.0;
        d.upper = 1.0;
        d.group = "mirror" + std::to_string(j / 2);  // each pitch/translation pair is declared coupled
        p.dofs.push_back(d);
    }
    Objective flux, sx, sy;
    flux.name = "flux";
    flux.transform = Transform::log;
    sx.name = "sigma_x";
    sx.transform = Transform::log;
    sx.target = Target::minimize;
    sy = sx;
    sy.name = "sigma_y";
    p.objectives = {flux, sx, sy};
    p.model_validity = true;
    return p;
}

double BeamlineProblem::optimum() const {
    return 2.0 * std::log(20.0);
}

BenchEvaluation BeamlineProblem::evaluate(const std::vector<double>& x, std::uint64_t noise_seed) const {
    const int d = 2 * m_;
    std::vector<double> z(d);
    for (int j = 0; j < d; ++j) z[j] = x[j] - 0.35 * std::sin(1.3 * j + 0.4);
    double sum_p2 = 0.0, sx2 = 0.05 * 0.05, sy2 = 0.05 * 0.05, p0 = 0.0, p1 = 0.0;
    for (int k = 0; k < m_; ++k) {
        const double th = 0.5 + 0.25 * k;
        const double p = std::cos(th) * z[2 * k] + std::sin(th) * z[2 * k + 1];
        const double q = -std::sin(th) * z[2 * k] + std::cos(th) * z[2 * k + 1];
        sum_p2 += p * p;
        (k % 2 == 0 ? sx2 : sy2) += (0.5 * q) * (0.5 * q);
        if (k == 0) p0 = p;
        if (k == 1) p1 = p;
    }
    sx2 += 0.1 * p0 * p0;
    sy2 += 0.1 * p1 * p1;
    const double log_flux = -sum_p2 / (2 * 0.5 * 0.5);
    const double log_sx = 0.5 * std::log(sx2), log_sy = 0.5 * std::log(sy2);
    BenchEvaluation e;
    if (std::exp(log_flux) < 0.01) {
        e.valid = false;
        e.reason = "beam lost (flux < 0.01)";
        e.fitness = e.true_fitness = std::nan("");
        return e;
    }
    e.true_fitness = log_flux - log_sx - log_sy;
    double nf = 0.0, nx = 0.0, ny = 0.0;
    if (noisy_) {
        std::mt19937_64 rng(noise_seed);
        std::normal_distribution<double> n(0.0, 0.02);
        nf = n(rng);
        nx = n(rng);
        ny = n(rng);
    }
    e.outputs["flux"] = std::exp(log_flux + nf);
    e.outputs["sigma_x"] = std::exp(log_sx + nx);
    e.outputs["sigma_y"] = std::exp(log_sy + ny);
    e.fitness = (log_flux + nf) - (log_sx + nx) - (log_sy + ny);
    return e;
}

}  // namespace alignd::bench
