#include "twin/optimum_search.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "twin/radical_inverse.h"

namespace alignd::twin {

namespace {

constexpr unsigned kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37};

double ssa_transmission(const Variant& v, const Optics& optics, const std::vector<double>& x) {
    return optics.trace(v.to_error(x)).ssa_transmission;
}

}  // namespace

double true_fitness(const Variant& v, const Optics& optics, const std::vector<double>& x) {
    return log_power_density(optics.trace(v.to_error(x)));
}

SearchResult pattern_search(const Variant& v, const Optics& optics, std::vector<double> x0,
                            double initial_step, double final_step) {
    const std::size_t d = v.dim();
    SearchResult r;
    r.x = std::move(x0);
    r.fitness = true_fitness(v, optics, r.x);
    r.evaluations = 1;
    // Poll directions: each axis, then each pair of axes both ways (the couplings make ridges that
    // run diagonally across pitch/translation pairs, where axis steps alone stall).
    std::vector<std::vector<double>> dirs;
    for (std::size_t i = 0; i < d; ++i)
        for (double sign : {1.0, -1.0}) {
            std::vector<double> u(d, 0.0);
            u[i] = sign;
            dirs.push_back(std::move(u));
        }
    for (std::size_t i = 0; i < d; ++i)
        for (std::size_t j = i + 1; j < d; ++j)
            for (double si : {1.0, -1.0})
                for (double sj : {1.0, -1.0}) {
                    std::vector<double> u(d, 0.0);
                    u[i] = si;
                    u[j] = sj;
                    dirs.push_back(std::move(u));
                }
    double step = initial_step;
    while (step >= final_step) {
        bool improved = false;
        for (const auto& u : dirs) {
            std::vector<double> y = r.x;
            bool changed = false;
            for (std::size_t i = 0; i < d; ++i) {
                if (u[i] == 0.0) continue;
                const DofSpec& s = v.dofs[i];
                y[i] = std::clamp(y[i] + u[i] * step * (s.search_hi - s.search_lo), s.search_lo, s.search_hi);
                changed = changed || y[i] != r.x[i];
            }
            if (!changed) continue;
            const double f = true_fitness(v, optics, y);
            ++r.evaluations;
            if (f > r.fitness) {
                r.x = std::move(y);
                r.fitness = f;
                improved = true;
                break;
            }
        }
        if (!improved) step *= 0.5;
    }
    return r;
}

SearchResult derive_optimum(const Variant& v, const Optics& optics, const SearchOptions& o) {
    const std::size_t d = v.dim();
    if (d > std::size(kPrimes)) throw InvalidInput("derive_optimum: too many DOFs");
    std::vector<std::pair<double, std::vector<double>>> candidates;
    int evaluations = 0;
    auto consider = [&](std::vector<double> x) {
        const double f = true_fitness(v, optics, x);
        ++evaluations;
        candidates.emplace_back(f, std::move(x));
    };
    if (d <= 4) {
        std::vector<int> idx(d, 0);
        const int n = std::max(2, o.grid_points);
        for (;;) {
            std::vector<double> x(d);
            for (std::size_t i = 0; i < d; ++i) {
                const DofSpec& s = v.dofs[i];
                x[i] = s.search_lo + (s.search_hi - s.search_lo) * idx[i] / (n - 1);
            }
            consider(std::move(x));
            std::size_t k = 0;
            while (k < d && ++idx[k] == n) idx[k++] = 0;
            if (k == d) break;
        }
    } else {
        for (int j = 1; j <= o.quasi_random; ++j) {
            std::vector<double> x(d);
            for (std::size_t i = 0; i < d; ++i) {
                const DofSpec& s = v.dofs[i];
                x[i] = s.search_lo + (s.search_hi - s.search_lo) * radical_inverse(j, kPrimes[i]);
            }
            consider(std::move(x));
        }
    }
    std::vector<double> fiducial(d);
    for (std::size_t i = 0; i < d; ++i)
        fiducial[i] = std::clamp(v.dofs[i].fiducial, v.dofs[i].search_lo, v.dofs[i].search_hi);
    consider(fiducial);
    std::sort(candidates.begin(), candidates.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    SearchResult best;
    best.fitness = -INFINITY;
    const int starts = std::min<int>(o.starts, static_cast<int>(candidates.size()));
    for (int k = 0; k < starts; ++k) {
        SearchResult r = pattern_search(v, optics, candidates[k].second, 0.125, o.final_step);
        evaluations += r.evaluations;
        if (r.fitness > best.fitness) best = std::move(r);
    }
    best.evaluations = evaluations;
    return best;
}

std::pair<double, double> half_flux_bounds(const Variant& v, const Optics& optics, std::size_t dof) {
    if (dof >= v.dim()) throw InvalidInput("half_flux_bounds: DOF index out of range");
    std::vector<double> x0(v.dim());
    for (std::size_t i = 0; i < v.dim(); ++i) x0[i] = v.dofs[i].fiducial;
    const double half = 0.5 * ssa_transmission(v, optics, x0);
    const DofSpec& s = v.dofs[dof];
    auto edge = [&](double limit) {
        std::vector<double> x = x0;
        double inside = x0[dof], outside = limit;
        x[dof] = outside;
        if (ssa_transmission(v, optics, x) > half) return limit;
        for (int it = 0; it < 60; ++it) {
            x[dof] = 0.5 * (inside + outside);
            (ssa_transmission(v, optics, x) > half ? inside : outside) = x[dof];
        }
        return 0.5 * (inside + outside);
    };
    return {edge(s.limit_lo), edge(s.limit_hi)};
}

}  // namespace alignd::twin
