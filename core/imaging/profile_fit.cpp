#include "core/imaging/profile_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>

namespace alignd::imaging {
namespace {

// Sum of squared residuals at p; the Gaussian factors go to `e` (when not null), so that the next
// Jacobian at an accepted p reuses them (the same expressions, so the same values).
double sse(std::span<const double> v, double x0, const Eigen::Vector4d& p, double* e = nullptr) {
    const double inv2s2 = 0.5 / (p[3] * p[3]);
    double s = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        const double dx = x0 + static_cast<double>(i) - p[2];
        const double g = std::exp(-dx * dx * inv2s2);
        if (e) e[i] = g;
        const double r = v[i] - (p[0] + p[1] * g);
        s += r * r;
    }
    return s;
}

// Profiles up to this length keep their Gaussian factors between the cost and the Jacobian (on the
// stack: the fit allocates nothing); longer ones recompute them.
constexpr std::size_t kCached = 4096;

}  // namespace

ProfileFit fit_gaussian_profile(std::span<const double> v, double x0, double center_guess,
                                double sigma_guess) {
    ProfileFit out;
    const std::size_t n = v.size();
    if (n < 5) return out;
    // Pedestal from the ends of the profile, amplitude from the maximum above it.
    const std::size_t tail = std::max<std::size_t>(1, n / 10);
    double ends = 0;
    for (std::size_t i = 0; i < tail; ++i) ends += v[i] + v[n - 1 - i];
    ends /= static_cast<double>(2 * tail);
    const double vmax = *std::max_element(v.begin(), v.end());
    const double last = x0 + static_cast<double>(n - 1);
    if (!std::isfinite(center_guess) || center_guess < x0 || center_guess > last)
        center_guess = x0 + static_cast<double>(std::max_element(v.begin(), v.end()) - v.begin());
    if (!std::isfinite(sigma_guess) || sigma_guess <= 0.3)
        sigma_guess = std::max(1.0, static_cast<double>(n) / 12);
    Eigen::Vector4d p(ends, vmax - ends, center_guess, sigma_guess);
    if (p[1] <= 0) return out;

    double cache[2][kCached];
    const bool cached = n <= kCached;
    double* cur = cached ? cache[0] : nullptr;      // factors at p
    double* trial_e = cached ? cache[1] : nullptr;  // factors at the trial point
    double cost = sse(v, x0, p, cur);
    double lambda = 1e-3;
    Eigen::Matrix4d JtJ;
    Eigen::Vector4d Jtr;
    bool converged = false;
    int it = 0;
    for (; it < 100 && !converged; ++it) {
        JtJ.setZero();
        Jtr.setZero();
        const double s = p[3], inv2s2 = 0.5 / (s * s);
        for (std::size_t i = 0; i < n; ++i) {
            const double dx = x0 + static_cast<double>(i) - p[2];
            const double e = cached ? cur[i] : std::exp(-dx * dx * inv2s2);
            const double model = p[0] + p[1] * e;
            Eigen::Vector4d J(1.0, e, p[1] * e * dx / (s * s), p[1] * e * dx * dx / (s * s * s));
            JtJ.noalias() += J * J.transpose();
            Jtr.noalias() += J * (v[i] - model);
        }
        // Marquardt's scaling: damping proportional to the diagonal keeps the step invariant to the
        // very different units of pedestal, amplitude and widths.
        bool improved = false;
        for (int tries = 0; tries < 12 && !improved; ++tries) {
            Eigen::Matrix4d A = JtJ;
            for (int k = 0; k < 4; ++k) A(k, k) += lambda * std::max(JtJ(k, k), 1e-300);
            const Eigen::Vector4d step = A.ldlt().solve(Jtr);
            Eigen::Vector4d trial = p + step;
            trial[3] = std::fabs(trial[3]);
            if (!step.allFinite() || trial[3] < 1e-3) {
                lambda *= 10;
                continue;
            }
            const double c = sse(v, x0, trial, trial_e);
            if (c < cost) {
                std::swap(cur, trial_e);
                const double rel = (cost - c) / std::max(cost, 1e-300);
                const double move = std::fabs(step[2]) + std::fabs(step[3]);
                p = trial;
                cost = c;
                lambda = std::max(lambda / 3, 1e-9);
                improved = true;
                if (rel < 1e-10 || move < 1e-7 * std::max(1.0, p[3])) converged = true;
            } else {
                lambda *= 4;
            }
        }
        if (!improved) converged = true;  // no descent direction left: a minimum to working precision
    }
    out.pedestal = p[0];
    out.amplitude = p[1];
    out.center = p[2];
    out.sigma = std::fabs(p[3]);
    out.iterations = it;
    out.ok = converged && p.allFinite() && p[1] > 0 && out.sigma > 0 && p[2] >= x0 && p[2] <= last &&
             out.sigma < static_cast<double>(n);
    return out;
}

}  // namespace alignd::imaging
