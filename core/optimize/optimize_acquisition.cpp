#include "core/optimize/optimize_acquisition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <numeric>

#include "core/error.h"
#include "core/sampling/sobol.h"

namespace alignd::optimize {

Box Box::intersect(const Box& other) const {
    Box b{lower.cwiseMax(other.lower), upper.cwiseMin(other.upper)};
    for (int i = 0; i < b.dim(); ++i)
        if (!(b.lower(i) <= b.upper(i)))
            throw InvalidInput("empty search box in dimension " + std::to_string(i) + " after intersection");
    return b;
}

Eigen::MatrixXd Box::clamp(const Eigen::MatrixXd& X) const {
    Eigen::MatrixXd out = X;
    for (Eigen::Index i = 0; i < out.rows(); ++i)
        out.row(i) = out.row(i).cwiseMax(lower.transpose()).cwiseMin(upper.transpose());
    return out;
}

namespace {

struct Problem {
    const acquisition::Acquisition* acq;
    int q, d;
    int evaluations = 0;
    double best_value = -std::numeric_limits<double>::infinity();
    std::vector<double> best_x;
};

double objective(const std::vector<double>& x, std::vector<double>& grad, void* data) {
    auto* p = static_cast<Problem*>(data);
    ++p->evaluations;
    // Row-major: x[i * d + j] = X(i, j).
    const Eigen::MatrixXd X =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(x.data(),
                                                                                                 p->q, p->d);
    Eigen::MatrixXd G;
    double v = p->acq->value(X, grad.empty() ? nullptr : &G);
    if (!std::isfinite(v)) {
        // A non-finite value carries no direction: report it as very bad and flat.
        v = -1e300;
        std::fill(grad.begin(), grad.end(), 0.0);
    } else if (!grad.empty()) {
        for (int i = 0; i < p->q; ++i)
            for (int j = 0; j < p->d; ++j) grad[i * p->d + j] = std::isfinite(G(i, j)) ? G(i, j) : 0.0;
    }
    if (v > p->best_value) {
        p->best_value = v;
        p->best_x = x;
    }
    return v;
}

// L-BFGS from one start; returns the best point evaluated (NLopt may stop on round-off after
// having improved, which is not a failure here).
OptimizeResult refine(const acquisition::Acquisition& acq, const Eigen::MatrixXd& start, const Box& box,
                      const OptimizeOptions& options, int max_evaluations) {
    const int q = static_cast<int>(start.rows()), d = static_cast<int>(start.cols());
    Problem p{&acq, q, d, 0, -std::numeric_limits<double>::infinity(), {}};
    std::vector<double> x(q * d), lo(q * d), hi(q * d);
    for (int i = 0; i < q; ++i)
        for (int j = 0; j < d; ++j) {
            x[i * d + j] = start(i, j);
            lo[i * d + j] = box.lower(j);
            hi[i * d + j] = box.upper(j);
        }
    nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(q * d));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_max_objective(objective, &p);
    opt.set_maxeval(std::max(1, max_evaluations));
    opt.set_ftol_rel(options.ftol_rel);
    double f = 0.0;
    try {
        opt.optimize(x, f);
    } catch (const std::exception&) {
        // roundoff_limited / failure: keep the best evaluated point below.
    }
    OptimizeResult r;
    r.evaluations = p.evaluations;
    if (p.best_x.empty()) {
        r.X = start;
        r.value = acq.value(start);
    } else {
        r.X = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            p.best_x.data(), q, d);
        r.value = p.best_value;
    }
    return r;
}

Eigen::MatrixXd raw_points(int n, const Box& box, std::uint64_t seed) {
    const Eigen::MatrixXd u = sampling::sobol(n, box.dim(), seed);
    return (u.array().rowwise() * (box.upper - box.lower).transpose().array()).rowwise() +
           box.lower.transpose().array();
}

}  // namespace

OptimizeResult optimize_joint(const acquisition::Acquisition& acquisition, int q, const Box& box,
                              const OptimizeOptions& options) {
    const int d = box.dim();
    if (d != acquisition.dim()) throw InvalidInput("optimize: box and acquisition dimensions differ");
    if (q < 1 || q > acquisition.max_batch())
        throw InvalidInput("optimize: batch of " + std::to_string(q) +
                           " points, the acquisition takes at most " +
                           std::to_string(acquisition.max_batch()));
    const int n_raw = std::max({1, options.restarts, options.raw_candidates / q});
    const int n_extra = static_cast<int>(options.extra_candidates.size());
    Eigen::MatrixXd candidates(static_cast<Eigen::Index>(n_raw + n_extra) * q, d);
    candidates.topRows(static_cast<Eigen::Index>(n_raw) * q) = raw_points(n_raw * q, box, options.seed);
    for (int e = 0; e < n_extra; ++e) {
        const Eigen::MatrixXd& b = options.extra_candidates[e];
        if (b.rows() != q || b.cols() != d)
            throw InvalidInput("optimize: an extra candidate batch has the wrong shape");
        candidates.middleRows(static_cast<Eigen::Index>(n_raw + e) * q, q) = box.clamp(b);
    }
    const Eigen::VectorXd raw_values = acquisition.screen_values(candidates, q);
    std::vector<int> order(raw_values.size());
    std::iota(order.begin(), order.end(), 0);
    auto key = [&](int i) {
        return std::isfinite(raw_values(i)) ? raw_values(i) : -std::numeric_limits<double>::infinity();
    };
    const int starts = std::min<int>(std::max(1, options.restarts), static_cast<int>(order.size()));
    std::partial_sort(order.begin(), order.begin() + starts, order.end(),
                      [&](int a, int b) { return key(a) > key(b); });
    // Successive halving: a short L-BFGS run from every start, then the most promising continue
    // (from where they stopped) with the rest of the evaluation budget.
    const bool halving = options.screen_evaluations > 0 && options.finalists > 0 &&
                         options.finalists < starts && options.screen_evaluations < options.max_evaluations;
    const int first_budget = halving ? options.screen_evaluations : options.max_evaluations;
    std::vector<OptimizeResult> runs;
    int evaluations = static_cast<int>(raw_values.size());
    for (int s = 0; s < starts; ++s) {
        const Eigen::MatrixXd start = candidates.middleRows(static_cast<Eigen::Index>(order[s]) * q, q);
        runs.push_back(refine(acquisition, start, box, options, first_budget));
        evaluations += runs.back().evaluations;
    }
    auto better = [](const OptimizeResult& a, const OptimizeResult& b) {
        const double va = std::isfinite(a.value) ? a.value : -std::numeric_limits<double>::infinity();
        const double vb = std::isfinite(b.value) ? b.value : -std::numeric_limits<double>::infinity();
        return va > vb;
    };
    std::stable_sort(runs.begin(), runs.end(), better);
    if (halving) {
        runs.resize(static_cast<std::size_t>(options.finalists));
        for (auto& r : runs) {
            if (r.evaluations < first_budget) continue;  // L-BFGS converged: nothing to continue
            OptimizeResult more =
                refine(acquisition, r.X, box, options, options.max_evaluations - first_budget);
            evaluations += more.evaluations;
            if (better(more, r)) r = std::move(more);
        }
        std::stable_sort(runs.begin(), runs.end(), better);
    }
    OptimizeResult best = std::move(runs.front());
    best.evaluations = evaluations;
    return best;
}

OptimizeResult optimize_sequential(const AcquisitionFactory& factory, int q, const Box& box,
                                   const OptimizeOptions& options) {
    const int d = box.dim();
    OptimizeResult out;
    out.X.resize(0, d);
    for (int k = 0; k < q; ++k) {
        const std::unique_ptr<acquisition::Acquisition> acq = factory(out.X);
        OptimizeOptions o = options;
        o.seed = options.seed + static_cast<std::uint64_t>(k) * 7919u;
        o.extra_candidates.clear();
        for (const auto& e : options.extra_candidates) o.extra_candidates.push_back(e.topRows(1));
        const OptimizeResult r = optimize_joint(*acq, 1, box, o);
        out.X.conservativeResize(k + 1, d);
        out.X.row(k) = r.X.row(0);
        if (k == 0) out.value = r.value;
        out.evaluations += r.evaluations;
    }
    return out;
}

}  // namespace alignd::optimize
