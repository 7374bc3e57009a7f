#include "core/imaging/gaussian2d_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>

namespace alignd::imaging {
namespace {

// Parameters: pedestal, amplitude, cx, cy, and the inverse covariance a, b, c.
using Params = Eigen::Matrix<double, 7, 1>;

// Sum of squared residuals at p; the Gaussian factors go to `e` when it is not null.
double sse(std::span<const float> v, int w, int h, double x0, double y0, const Params& p, double* e) {
    double s = 0;
    for (int j = 0; j < h; ++j) {
        const double dy = y0 + j - p[3];
        const float* row = v.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(w);
        double sr = 0;
        for (int i = 0; i < w; ++i) {
            const double dx = x0 + i - p[2];
            const double q = p[4] * dx * dx + 2 * p[5] * dx * dy + p[6] * dy * dy;
            const double g = std::exp(-0.5 * q);
            if (e)
                e[static_cast<std::size_t>(j) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i)] =
                    g;
            const double r = row[i] - (p[0] + p[1] * g);
            sr += r * r;
        }
        s += sr;
    }
    return s;
}

bool positive_definite(const Params& p) {
    return p[4] > 0 && p[6] > 0 && p[4] * p[6] - p[5] * p[5] > 0;
}

}  // namespace

Gaussian2dFit fit_gaussian_2d(std::span<const float> v, int w, int h, double x0, double y0, double cx,
                              double cy, double sx, double sy, double amplitude, std::span<double> scratch) {
    Gaussian2dFit out;
    if (w < 3 || h < 3 || static_cast<std::size_t>(w) * static_cast<std::size_t>(h) > v.size()) return out;
    if (!(sx > 0 && sy > 0 && amplitude > 0 && std::isfinite(cx) && std::isfinite(cy))) return out;
    Params p;
    p << 0.0, amplitude, cx, cy, 1 / (sx * sx), 0.0, 1 / (sy * sy);
    const std::size_t wh = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    const bool cached = scratch.size() >= 2 * wh;
    double* cur = cached ? scratch.data() : nullptr;           // factors at p
    double* trial_e = cached ? scratch.data() + wh : nullptr;  // factors at the trial point
    double cost = sse(v, w, h, x0, y0, p, cur);
    double lambda = 1e-3;
    bool converged = false;
    int it = 0;
    for (; it < 50 && !converged; ++it) {
        // J^T J (upper triangle) and J^T r at p; dm/d(a, b, c) = -A g (dx^2 / 2, dx dy, dy^2 / 2).
        double H[7][7] = {}, g7[7] = {};
        for (int j = 0; j < h; ++j) {
            const double dy = y0 + j - p[3];
            const float* row = v.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(w);
            for (int i = 0; i < w; ++i) {
                const double dx = x0 + i - p[2];
                const double e =
                    cached ? cur[static_cast<std::size_t>(j) * static_cast<std::size_t>(w) +
                                 static_cast<std::size_t>(i)]
                           : std::exp(-0.5 * (p[4] * dx * dx + 2 * p[5] * dx * dy + p[6] * dy * dy));
                const double ae = p[1] * e;
                const double r = row[i] - (p[0] + ae);
                const double J[7] = {1.0,
                                     e,
                                     ae * (p[4] * dx + p[5] * dy),
                                     ae * (p[5] * dx + p[6] * dy),
                                     -0.5 * ae * dx * dx,
                                     -ae * dx * dy,
                                     -0.5 * ae * dy * dy};
                for (int k = 0; k < 7; ++k) {
                    g7[k] += J[k] * r;
                    for (int l = k; l < 7; ++l) H[k][l] += J[k] * J[l];
                }
            }
        }
        Eigen::Matrix<double, 7, 7> JtJ;
        Params Jtr;
        for (int k = 0; k < 7; ++k) {
            Jtr[k] = g7[k];
            for (int l = k; l < 7; ++l) JtJ(k, l) = JtJ(l, k) = H[k][l];
        }
        // Marquardt's scaling, as in the profile fit: the parameters' units differ by orders.
        bool improved = false;
        for (int tries = 0; tries < 12 && !improved; ++tries) {
            Eigen::Matrix<double, 7, 7> M = JtJ;
            for (int k = 0; k < 7; ++k) M(k, k) += lambda * std::max(JtJ(k, k), 1e-300);
            const Params step = M.ldlt().solve(Jtr);
            const Params trial = p + step;
            if (!step.allFinite() || !positive_definite(trial)) {
                lambda *= 10;
                continue;
            }
            const double c = sse(v, w, h, x0, y0, trial, trial_e);
            if (c < cost) {
                std::swap(cur, trial_e);
                const double rel = (cost - c) / std::max(cost, 1e-300);
                const double move = std::fabs(step[2]) + std::fabs(step[3]) + std::fabs(step[4]) / p[4] +
                                    std::fabs(step[6]) / p[6];
                p = trial;
                cost = c;
                lambda = std::max(lambda / 3, 1e-9);
                improved = true;
                if (rel < 1e-10 || move < 1e-7) converged = true;
            } else {
                lambda *= 4;
            }
        }
        if (!improved) converged = true;  // no descent direction left: a minimum to working precision
    }
    out.iterations = it;
    if (!p.allFinite() || !positive_definite(p)) return out;
    const double det = p[4] * p[6] - p[5] * p[5];
    out.pedestal = p[0];
    out.amplitude = p[1];
    out.center_x = p[2];
    out.center_y = p[3];
    out.vxx = p[6] / det;
    out.vyy = p[4] / det;
    out.vxy = -p[5] / det;
    out.ok = converged && p[1] > 0 && p[2] >= x0 && p[2] <= x0 + w - 1 && p[3] >= y0 && p[3] <= y0 + h - 1 &&
             std::sqrt(out.vxx) < w && std::sqrt(out.vyy) < h;
    return out;
}

}  // namespace alignd::imaging
