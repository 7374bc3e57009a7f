#include "core/gp/gp.h"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/gp/cholesky_inverse.h"
#include "core/gp/jitter_cholesky.h"

namespace alignd::gp {

struct GaussianProcess::Workspace {
    Eigen::MatrixXd Z, Kf, R, L, W, Kinv;
    Eigen::VectorXd alpha;
    double jitter = 0.0;
};

namespace {

constexpr double kLogTwoPi = 1.8378770664093453;  // log(2 pi)

std::string shape(Eigen::Index rows, Eigen::Index cols) {
    return std::to_string(rows) + "x" + std::to_string(cols);
}

double normal_log_density(double x, double loc, double scale, double* dlogp) {
    const double z = (x - loc) / scale;
    if (dlogp) *dlogp = -z / scale;
    return -0.5 * z * z - std::log(scale) - 0.5 * kLogTwoPi;
}

}  // namespace

GaussianProcess::GaussianProcess(int dim, GPOptions options)
    : dim_(dim), options_(std::move(options)), kernel_(options_.kernel, dim) {
    if (!(options_.noise_floor > 0.0))
        throw InvalidInput("GP: the noise floor must be positive, got " +
                           std::to_string(options_.noise_floor));
    theta_ = default_hyperparameters();
    X_.resize(0, dim_);
    Z_.resize(0, dim_);
    refactorize();
}

// ---------------------------------------------------------------------------------------------
// hyperparameters

int GaussianProcess::num_hyperparameters() const {
    return kernel_.num_hyperparameters() + 2;
}

std::vector<std::string> GaussianProcess::hyperparameter_names() const {
    auto names = kernel_.hyperparameter_names();
    names.push_back("noise");
    names.push_back("mean");
    return names;
}

Eigen::VectorXd GaussianProcess::lower_bounds() const {
    Eigen::VectorXd lb(num_hyperparameters());
    const auto& tr = kernel_.transform();
    lb(0) = std::log(1e-4);
    lb.segment(1, tr.num_lengthscales()).setConstant(std::log(1e-3));
    lb.segment(1 + tr.num_lengthscales(), tr.num_skew()).setConstant(-std::numbers::pi);
    lb(idx_noise()) = std::log(options_.noise_floor);
    lb(idx_mean()) = -10.0;
    return lb;
}

Eigen::VectorXd GaussianProcess::upper_bounds() const {
    Eigen::VectorXd ub(num_hyperparameters());
    const auto& tr = kernel_.transform();
    ub(0) = std::log(1e3);
    ub.segment(1, tr.num_lengthscales()).setConstant(std::log(1e3));
    ub.segment(1 + tr.num_lengthscales(), tr.num_skew()).setConstant(std::numbers::pi);
    ub(idx_noise()) = std::max(std::log(10.0), std::log(options_.noise_floor));
    ub(idx_mean()) = 10.0;
    return ub;
}

Eigen::VectorXd GaussianProcess::default_hyperparameters() const {
    // The prior modes (in the log coordinates): where a fit without history starts.
    Eigen::VectorXd theta = Eigen::VectorXd::Zero(num_hyperparameters());
    const auto& tr = kernel_.transform();
    theta(0) = options_.priors.outputscale.loc;
    theta.segment(1, tr.num_lengthscales()).setConstant(options_.priors.lengthscale.loc);
    theta(idx_noise()) = options_.priors.noise.loc;
    return clamped(theta);
}

Eigen::VectorXd GaussianProcess::clamped(Eigen::VectorXd theta) const {
    return theta.cwiseMax(lower_bounds()).cwiseMin(upper_bounds());
}

void GaussianProcess::set_hyperparameters(const Eigen::VectorXd& theta) {
    if (theta.size() != num_hyperparameters())
        throw InvalidInput("GP: expected " + std::to_string(num_hyperparameters()) +
                           " hyperparameters, got " + std::to_string(theta.size()));
    if (!theta.allFinite()) throw InvalidInput("GP: hyperparameters contain NaN or inf");
    const Eigen::VectorXd previous = theta_;
    theta_ = clamped(theta);
    try {
        refactorize();
    } catch (...) {
        theta_ = previous;
        refactorize();
        throw;
    }
}

double GaussianProcess::outputscale() const {
    return std::exp(theta_(0));
}
Eigen::VectorXd GaussianProcess::lengthscales() const {
    const auto& tr = kernel_.transform();
    if (tr.kind() == kernel::TransformKind::isotropic)
        return Eigen::VectorXd::Constant(dim_, std::exp(theta_(1)));
    return theta_.segment(1, dim_).array().exp();
}
Eigen::VectorXd GaussianProcess::skew() const {
    const auto& tr = kernel_.transform();
    return theta_.segment(1 + tr.num_lengthscales(), tr.num_skew());
}
Eigen::MatrixXd GaussianProcess::skew_matrix() const {
    return kernel_.transform().skew_matrix(theta_.segment(1, kernel_.transform().num_parameters()));
}
double GaussianProcess::noise() const {
    return std::exp(theta_(idx_noise()));
}
double GaussianProcess::mean_constant() const {
    return theta_(idx_mean());
}
Eigen::MatrixXd GaussianProcess::transform_matrix() const {
    return kernel_.transform_matrix();
}
double GaussianProcess::noise_variance() const {
    return noise() * y_scale_ * y_scale_;
}

void GaussianProcess::set_outputscale(double a2) {
    Eigen::VectorXd t = theta_;
    t(0) = std::log(a2);
    set_hyperparameters(t);
}
void GaussianProcess::set_lengthscales(const Eigen::VectorXd& lengthscales) {
    const int m = kernel_.transform().num_lengthscales();
    if (lengthscales.size() != m)
        throw InvalidInput("GP: expected " + std::to_string(m) + " lengthscales, got " +
                           std::to_string(lengthscales.size()));
    Eigen::VectorXd t = theta_;
    t.segment(1, m) = lengthscales.array().log();
    set_hyperparameters(t);
}
void GaussianProcess::set_skew(const Eigen::VectorXd& skew) {
    const auto& tr = kernel_.transform();
    if (skew.size() != tr.num_skew())
        throw InvalidInput("GP: expected " + std::to_string(tr.num_skew()) + " skew entries, got " +
                           std::to_string(skew.size()));
    Eigen::VectorXd t = theta_;
    t.segment(1 + tr.num_lengthscales(), tr.num_skew()) = skew;
    set_hyperparameters(t);
}
void GaussianProcess::set_noise(double noise_variance) {
    Eigen::VectorXd t = theta_;
    t(idx_noise()) = std::log(noise_variance);
    set_hyperparameters(t);
}
void GaussianProcess::set_mean_constant(double mean) {
    Eigen::VectorXd t = theta_;
    t(idx_mean()) = mean;
    set_hyperparameters(t);
}

// ---------------------------------------------------------------------------------------------
// data

void GaussianProcess::validate(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                               const std::optional<Eigen::VectorXd>& known_noise, const char* where) const {
    if (X.cols() != dim_ || X.rows() != y.size())
        throw InvalidInput(std::string("GP ") + where + ": X is " + shape(X.rows(), X.cols()) +
                           " and y has " + std::to_string(y.size()) + " entries; expected n x " +
                           std::to_string(dim_) + " and n");
    if (known_noise && known_noise->size() != y.size())
        throw InvalidInput(std::string("GP ") + where + ": " + std::to_string(known_noise->size()) +
                           " known noise variances for " + std::to_string(y.size()) + " observations");
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
        if (!std::isfinite(y(i)))
            throw InvalidInput(std::string("GP ") + where + ": observation " + std::to_string(i) +
                               " has y = " + std::to_string(y(i)) +
                               "; NaN and inf are rejected (the model is unchanged)");
        if (!X.row(i).allFinite())
            throw InvalidInput(std::string("GP ") + where + ": input row " + std::to_string(i) +
                               " contains NaN or inf (the model is unchanged)");
        if (known_noise && !(std::isfinite((*known_noise)(i)) && (*known_noise)(i) >= 0.0))
            throw InvalidInput(std::string("GP ") + where + ": known noise of observation " +
                               std::to_string(i) + " is " + std::to_string((*known_noise)(i)) +
                               "; need a finite value >= 0");
    }
}

void GaussianProcess::standardize() {
    const Eigen::Index n = y_.size();
    y_mean_ = n > 0 ? y_.mean() : 0.0;
    // Population standard deviation (as scikit-learn's normalize_y). A constant output (or n = 1)
    // keeps scale 1 rather than dividing by zero.
    const double sd = n > 0 ? std::sqrt((y_.array() - y_mean_).square().mean()) : 0.0;
    y_scale_ = sd > 1e-12 * std::max(1.0, std::fabs(y_mean_)) ? sd : 1.0;
    y_std_ = (y_.array() - y_mean_) / y_scale_;
    known_ = known_raw_ / (y_scale_ * y_scale_);
}

void GaussianProcess::set_data(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                               const std::optional<Eigen::VectorXd>& known_noise) {
    validate(X, y, known_noise, "set_data");
    GaussianProcess before = *this;  // a failed factorization leaves the model as it was
    X_ = X;
    y_ = y;
    known_raw_ = known_noise ? *known_noise : Eigen::VectorXd::Zero(y.size());
    standardize();
    try {
        refactorize();
    } catch (...) {
        *this = std::move(before);
        throw;
    }
}

Eigen::VectorXd GaussianProcess::train_targets() const {
    return y_;
}

void GaussianProcess::factorize(const Eigen::VectorXd& theta, kernel::Kernel& k, Workspace& ws) const {
    k.set_hyperparameters(theta.head(k.num_hyperparameters()));
    const Eigen::Index n = X_.rows();
    ws.Z = k.transform_inputs(X_);
    k.gram_symmetric(ws.Z, ws.Kf, &ws.R);
    const double noise = std::exp(theta(idx_noise()));
    ws.jitter = jitter_cholesky(ws.Kf, (known_.array() + noise).matrix(), dim_, ws.L);
    ws.alpha = y_std_.array() - theta(idx_mean());
    if (n == 0) return;
    ws.L.triangularView<Eigen::Lower>().solveInPlace(ws.alpha);
    ws.L.transpose().triangularView<Eigen::Upper>().solveInPlace(ws.alpha);
}

void GaussianProcess::refactorize() {
    Workspace ws;
    factorize(theta_, kernel_, ws);
    Z_ = std::move(ws.Z);
    L_ = std::move(ws.L);
    alpha_ = std::move(ws.alpha);
    jitter_ = ws.jitter;
}

void GaussianProcess::add_observations(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                       const std::optional<Eigen::VectorXd>& known_noise) {
    validate(X, y, known_noise, "add_observations");
    if (X.rows() == 0) return;
    if (X_.rows() == 0) {
        set_data(X, y, known_noise);
        return;
    }
    const Eigen::Index n0 = X_.rows(), m = X.rows();
    const Eigen::VectorXd known_new = known_noise ? *known_noise : Eigen::VectorXd::Zero(m);
    X_.conservativeResize(n0 + m, Eigen::NoChange);
    X_.bottomRows(m) = X;
    y_.conservativeResize(n0 + m);
    y_.tail(m) = y;
    known_raw_.conservativeResize(n0 + m);
    known_raw_.tail(m) = known_new;
    // Standardization is kept (the next fit() recomputes it), so the old factor stays valid.
    y_std_.conservativeResize(n0 + m);
    y_std_.tail(m) = (y.array() - y_mean_) / y_scale_;
    known_.conservativeResize(n0 + m);
    known_.tail(m) = known_new / (y_scale_ * y_scale_);
    const Eigen::MatrixXd Znew = kernel_.transform_inputs(X);
    const double diag_add = noise() + jitter_;
    Eigen::MatrixXd kvec;
    bool ok = true;
    for (Eigen::Index p = 0; p < m && ok; ++p) {
        // Rank-one extension of the Cholesky factor (O(n^2)): with l = L^-1 k and
        // l_nn = sqrt(k(x,x) + noise - l^T l), [[L, 0], [l^T, l_nn]] factors the grown matrix.
        const Eigen::Index n = n0 + p;
        kernel_.gram(Znew.row(p), Z_, kvec);
        Eigen::VectorXd l = kvec.row(0).transpose();
        L_.topLeftCorner(n, n).triangularView<Eigen::Lower>().solveInPlace(l);
        const double kss = kernel_.outputscale() + diag_add + known_(n);
        const double d2 = kss - l.squaredNorm();
        if (!(d2 > 1e-12 * kss)) {
            ok = false;  // numerically singular extension: fall back to a full factorization
            break;
        }
        L_.conservativeResize(n + 1, n + 1);
        L_.row(n).head(n) = l.transpose();
        L_.col(n).head(n).setZero();
        L_(n, n) = std::sqrt(d2);
        Z_.conservativeResize(n + 1, Eigen::NoChange);
        Z_.row(n) = Znew.row(p);
    }
    if (!ok) {
        refactorize();
        return;
    }
    alpha_ = y_std_.array() - mean_constant();
    L_.triangularView<Eigen::Lower>().solveInPlace(alpha_);
    L_.transpose().triangularView<Eigen::Upper>().solveInPlace(alpha_);
}

GaussianProcess GaussianProcess::condition_on(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) const {
    GaussianProcess copy = *this;
    copy.add_observations(X, y);
    return copy;
}

// ---------------------------------------------------------------------------------------------
// marginal likelihood

double GaussianProcess::lml(const Eigen::VectorXd& theta, const Workspace& ws) const {
    // Rasmussen and Williams Eq. 2.30: -1/2 r^T K^-1 r - sum log L_ii - n/2 log 2 pi, r = y - m.
    const Eigen::Index n = X_.rows();
    if (n == 0) return 0.0;
    const double fit_term = (y_std_.array() - theta(idx_mean())).matrix().dot(ws.alpha);
    return -0.5 * fit_term - ws.L.diagonal().array().log().sum() - 0.5 * static_cast<double>(n) * kLogTwoPi;
}

void GaussianProcess::lml_gradient(const Eigen::VectorXd& theta, const kernel::Kernel& k, Workspace& ws,
                                   Eigen::Ref<Eigen::VectorXd> grad) const {
    // Rasmussen and Williams Eq. 5.9: d LML / d theta = tr(W dK/dtheta), W = 1/2 (alpha alpha^T - K^-1).
    grad.setZero();
    const Eigen::Index n = X_.rows();
    if (n == 0) return;
    // Every n x n buffer lives in the workspace: reused across the optimizer's evaluations.
    cholesky_inverse(ws.L, ws.Kinv, ws.W);  // W is scratch here
    ws.W.noalias() = 0.5 * (ws.alpha * ws.alpha.transpose());
    ws.W -= 0.5 * ws.Kinv;
    const double trace_w = ws.W.trace();
    k.backprop_gram(X_, ws.Kf, ws.R, ws.W, grad.head(k.num_hyperparameters()));
    // dK/dlog noise = noise I; the jitter is not a hyperparameter.
    grad(idx_noise()) = std::exp(theta(idx_noise())) * trace_w;
    grad(idx_mean()) = ws.alpha.sum();  // d/dm of -1/2 (y - m)^T K^-1 (y - m)
}

double GaussianProcess::log_marginal_likelihood() const {
    const Eigen::Index n = X_.rows();
    if (n == 0) return 0.0;
    const double fit_term = (y_std_.array() - mean_constant()).matrix().dot(alpha_);
    return -0.5 * fit_term - L_.diagonal().array().log().sum() - 0.5 * static_cast<double>(n) * kLogTwoPi;
}

double GaussianProcess::leave_one_out_log_predictive() const {
    const Eigen::Index n = X_.rows();
    if (n == 0) return 0.0;
    // Rasmussen and Williams Eqs. 5.10-5.12: with K the noisy kernel matrix and alpha = K^-1 (y - m),
    // mu_i - y_i = -alpha_i / [K^-1]_ii and sigma_i^2 = 1 / [K^-1]_ii, all from one factorization.
    Eigen::MatrixXd Kinv, scratch;
    cholesky_inverse(L_, Kinv, scratch);
    const Eigen::VectorXd kinv_diag = Kinv.diagonal();
    double total = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
        const double var = 1.0 / kinv_diag(i);
        const double r = alpha_(i) * var;  // y_i - mu_i
        total += -0.5 * std::log(var) - r * r / (2.0 * var) - 0.5 * kLogTwoPi;
    }
    return total;
}

Eigen::VectorXd GaussianProcess::log_marginal_likelihood_gradient() const {
    Workspace ws;
    kernel::Kernel k = kernel_;
    factorize(theta_, k, ws);
    Eigen::VectorXd grad(num_hyperparameters());
    lml_gradient(theta_, k, ws, grad);
    return grad;
}

namespace {

double log_prior_at(const Eigen::VectorXd& theta, const Priors& priors, const kernel::Transform& tr,
                    int idx_noise, int idx_mean, Eigen::VectorXd* gradient) {
    if (gradient) gradient->setZero(theta.size());
    if (!priors.enabled) return 0.0;
    double lp = 0.0, g = 0.0;
    auto term = [&](int i, double loc, double scale) {
        lp += normal_log_density(theta(i), loc, scale, &g);
        if (gradient) (*gradient)(i) += g;
    };
    term(0, priors.outputscale.loc, priors.outputscale.scale);
    const LogNormalPrior& ls = priors.lengthscale;
    for (int i = 0; i < tr.num_lengthscales(); ++i) term(1 + i, ls.loc, ls.scale);
    for (int i = 0; i < tr.num_skew(); ++i) term(1 + tr.num_lengthscales() + i, 0.0, priors.skew_scale);
    term(idx_noise, priors.noise.loc, priors.noise.scale);
    term(idx_mean, 0.0, priors.mean_scale);
    return lp;
}

}  // namespace

double GaussianProcess::log_prior(Eigen::VectorXd* gradient) const {
    return log_prior_at(theta_, options_.priors, kernel_.transform(), idx_noise(), idx_mean(), gradient);
}

double GaussianProcess::objective(Eigen::VectorXd* gradient) const {
    if (!gradient) return log_marginal_likelihood() + log_prior();
    Eigen::VectorXd gp;
    const double lp = log_prior(&gp);
    *gradient = log_marginal_likelihood_gradient() + gp;
    return log_marginal_likelihood() + lp;
}

// ---------------------------------------------------------------------------------------------
// fitting

namespace {

struct FitContext {
    std::function<double(const Eigen::VectorXd&, Eigen::VectorXd*)> evaluate;
    std::vector<int> free;  // indices of the optimized hyperparameters
    Eigen::VectorXd theta;  // full vector; the free entries are overwritten per evaluation
    Eigen::VectorXd grad;
    double best = -std::numeric_limits<double>::infinity();
    Eigen::VectorXd best_theta;
    int evaluations = 0;
};

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
    auto& ctx = *static_cast<FitContext*>(data);
    for (unsigned i = 0; i < n; ++i) ctx.theta(ctx.free[i]) = x[i];
    ++ctx.evaluations;
    double value;
    try {
        value = ctx.evaluate(ctx.theta, grad ? &ctx.grad : nullptr);
    } catch (const NumericalError&) {
        value = -std::numeric_limits<double>::infinity();
    }
    if (!std::isfinite(value) || (grad && !ctx.grad.allFinite())) {
        // An unfactorizable or non-finite point: report it as very bad with no slope so that the
        // line search backs off; it never becomes the answer.
        if (grad)
            for (unsigned i = 0; i < n; ++i) grad[i] = 0.0;
        return -1e300;
    }
    if (grad)
        for (unsigned i = 0; i < n; ++i) grad[i] = ctx.grad(ctx.free[i]);
    if (value > ctx.best) {
        ctx.best = value;
        ctx.best_theta = ctx.theta;
    }
    return value;
}

}  // namespace

namespace {

// L-BFGS from every start within the bounds; the best objective seen over all starts wins.
// `first_is_warm`: start 0 is the warm start (reported as restart 0).
FitReport run_starts(const std::function<double(const Eigen::VectorXd&, Eigen::VectorXd*)>& evaluate,
                     const std::vector<int>& free, const std::vector<Eigen::VectorXd>& starts,
                     const Eigen::VectorXd& lb, const Eigen::VectorXd& ub, const FitOptions& options,
                     bool first_is_warm, Eigen::VectorXd& best_theta) {
    FitReport report;
    FitContext ctx;
    ctx.free = free;
    ctx.evaluate = evaluate;
    double best = -std::numeric_limits<double>::infinity();
    best_theta = starts.front();
    const auto nfree = static_cast<unsigned>(free.size());
    std::vector<double> lbv(nfree), ubv(nfree), x(nfree);
    for (unsigned i = 0; i < nfree; ++i) {
        lbv[i] = lb(free[i]);
        ubv[i] = ub(free[i]);
    }
    // Runs L-BFGS from `start` for at most `evaluations`; returns the best point seen in ctx.
    auto run = [&](const Eigen::VectorXd& start, int evaluations) {
        ctx.theta = start;
        ctx.best = -std::numeric_limits<double>::infinity();
        ctx.best_theta = start;
        if (nfree == 0) {
            nlopt_objective(0, nullptr, nullptr, &ctx);
            return;
        }
        nlopt::opt opt(nlopt::LD_LBFGS, nfree);
        opt.set_lower_bounds(lbv);
        opt.set_upper_bounds(ubv);
        opt.set_max_objective(&nlopt_objective, &ctx);
        opt.set_maxeval(std::max(1, evaluations));
        opt.set_ftol_rel(options.ftol_rel);
        opt.set_xtol_rel(options.xtol_rel);
        for (unsigned i = 0; i < nfree; ++i) x[i] = start(free[i]);
        double f = 0.0;
        try {
            opt.optimize(x, f);
        } catch (const std::exception&) {
            // NLopt's roundoff-limited and similar stops: the best point seen is kept.
        }
    };
    const int budget = std::max(1, options.max_iterations);
    const bool screen =
        starts.size() > 1 && options.screening_iterations > 0 && options.screening_iterations < budget;
    std::vector<Eigen::VectorXd> reached(starts.size());
    std::vector<int> used(starts.size(), 0);
    std::size_t winner = 0;
    for (std::size_t s = 0; s < starts.size(); ++s) {
        ctx.evaluations = 0;
        run(starts[s], screen ? options.screening_iterations : budget);
        report.restart_objectives.push_back(ctx.best);
        report.total_evaluations += ctx.evaluations;
        reached[s] = ctx.best_theta;
        used[s] = ctx.evaluations;
        if (ctx.best > best) {
            best = ctx.best;
            best_theta = ctx.best_theta;
            winner = s;
        }
    }
    if (screen && std::isfinite(best) && used[winner] >= options.screening_iterations) {
        // The screen's winner continues from where it stopped (a fresh L-BFGS memory).
        ctx.evaluations = 0;
        run(reached[winner], budget - used[winner]);
        report.total_evaluations += ctx.evaluations;
        used[winner] += ctx.evaluations;
        if (ctx.best > best) {
            best = ctx.best;
            best_theta = ctx.best_theta;
        }
        report.restart_objectives[winner] = best;
    }
    report.winning_restart = static_cast<int>(winner) + (first_is_warm ? 0 : 1);
    report.iterations = used[winner];
    report.objective = best;
    return report;
}

}  // namespace

std::vector<Eigen::VectorXd> GaussianProcess::fit_starts(const FitOptions& options) const {
    // Starting points: the previous fit (or the prior modes), then draws from the priors.
    std::vector<Eigen::VectorXd> starts;
    const Priors& priors = options_.priors;
    Eigen::VectorXd base = fitted_ ? theta_ : default_hyperparameters();
    if (!fitted_ && X_.rows() >= 2) {
        // Median heuristic (e.g. Garreau et al. 2017): every lengthscale at the median pairwise
        // distance, so the median scaled distance is 1, whatever the prior's mode. Measured with the
        // earlier dimension-scaled prior, whose mode (11.6 at d = 8) gave an almost constant kernel
        // on [0,1]^d: L-BFGS crawled from there (d = 8, n = 128: 194 evaluations to a worse optimum,
        // against 131).
        std::vector<double> dist;
        dist.reserve(static_cast<std::size_t>(X_.rows() * (X_.rows() - 1) / 2));
        for (Eigen::Index i = 0; i < X_.rows(); ++i)
            for (Eigen::Index j = 0; j < i; ++j) dist.push_back((X_.row(i) - X_.row(j)).norm());
        auto mid = dist.begin() + static_cast<std::ptrdiff_t>(dist.size() / 2);
        std::nth_element(dist.begin(), mid, dist.end());
        if (*mid > 0.0) base.segment(1, kernel_.transform().num_lengthscales()).setConstant(std::log(*mid));
    }
    base = clamped(base);
    if (options.warm_start || options.random_restarts <= 0) starts.push_back(base);
    std::mt19937_64 rng(options.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    const auto& tr = kernel_.transform();
    const LogNormalPrior& ls = priors.lengthscale;
    for (int r = 0; r < options.random_restarts; ++r) {
        Eigen::VectorXd t = base;
        t(0) = priors.outputscale.loc + priors.outputscale.scale * normal(rng);
        for (int i = 0; i < tr.num_lengthscales(); ++i) t(1 + i) = ls.loc + ls.scale * normal(rng);
        for (int i = 0; i < tr.num_skew(); ++i)
            t(1 + tr.num_lengthscales() + i) = priors.skew_scale * normal(rng);
        if (options_.learn_noise) t(idx_noise()) = priors.noise.loc + priors.noise.scale * normal(rng);
        if (options_.learn_mean) t(idx_mean()) = 0.0;
        starts.push_back(clamped(t));
    }
    return starts;
}

FitReport GaussianProcess::fit(const FitOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    if (X_.rows() == 0) throw InvalidInput("GP fit: no observations (call set_data first)");
    standardize();

    std::vector<int> free;
    for (int i = 0; i < num_hyperparameters(); ++i) {
        if (i == idx_noise() && !options_.learn_noise) continue;
        if (i == idx_mean() && !options_.learn_mean) continue;
        free.push_back(i);
    }

    kernel::Kernel k = kernel_;
    Workspace ws;
    Eigen::VectorXd prior_grad;
    const Priors& priors = options_.priors;
    auto evaluate = [&](const Eigen::VectorXd& theta, Eigen::VectorXd* grad) {
        factorize(theta, k, ws);
        double value = lml(theta, ws);
        value +=
            log_prior_at(theta, priors, k.transform(), idx_noise(), idx_mean(), grad ? &prior_grad : nullptr);
        if (grad) {
            grad->resize(theta.size());
            lml_gradient(theta, k, ws, *grad);
            *grad += prior_grad;
        }
        return value;
    };

    Eigen::VectorXd best_theta;
    FitReport report = run_starts(evaluate, free, fit_starts(options), lower_bounds(), upper_bounds(),
                                  options, options.warm_start || options.random_restarts <= 0, best_theta);
    if (!std::isfinite(report.objective)) {
        std::ostringstream msg;
        msg << "GP fit: no restart reached a finite objective (n = " << X_.rows() << ", d = " << dim_ << ")";
        throw NumericalError(msg.str());
    }
    theta_ = best_theta;
    refactorize();
    fitted_ = true;
    report.log_marginal_likelihood = log_marginal_likelihood();
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
}

FitReport GaussianProcess::fit_shared(const std::vector<GaussianProcess*>& models,
                                      const FitOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    if (models.empty()) throw InvalidInput("GP fit_shared: no models");
    GaussianProcess& first = *models.front();
    for (std::size_t m = 0; m < models.size(); ++m) {
        const GaussianProcess& g = *models[m];
        if (g.X_.rows() == 0)
            throw InvalidInput("GP fit_shared: model " + std::to_string(m) + " has no observations");
        if (g.num_hyperparameters() != first.num_hyperparameters() || g.dim_ != first.dim_)
            throw InvalidInput("GP fit_shared: model " + std::to_string(m) +
                               " has a different hyperparameter layout than model 0");
    }
    for (GaussianProcess* g : models) g->standardize();

    // Everything but the constant mean is shared; each model's mean stays where it was set.
    std::vector<int> free;
    for (int i = 0; i < first.num_hyperparameters(); ++i) {
        if (i == first.idx_noise() && !first.options_.learn_noise) continue;
        if (i == first.idx_mean()) continue;
        free.push_back(i);
    }
    std::vector<kernel::Kernel> kernels;
    for (GaussianProcess* g : models) kernels.push_back(g->kernel_);
    std::vector<Workspace> ws(models.size());
    Eigen::VectorXd prior_grad, model_grad, model_theta;
    auto evaluate = [&](const Eigen::VectorXd& theta, Eigen::VectorXd* grad) {
        // Sum of the models' log marginal likelihoods plus the shared prior, counted once.
        double value = log_prior_at(theta, first.options_.priors, first.kernel_.transform(),
                                    first.idx_noise(), first.idx_mean(), grad ? &prior_grad : nullptr);
        if (grad) {
            *grad = prior_grad;
            (*grad)(first.idx_mean()) = 0.0;
        }
        for (std::size_t m = 0; m < models.size(); ++m) {
            const GaussianProcess& g = *models[m];
            model_theta = theta;
            model_theta(g.idx_mean()) = g.theta_(g.idx_mean());
            g.factorize(model_theta, kernels[m], ws[m]);
            value += g.lml(model_theta, ws[m]);
            if (grad) {
                model_grad.resize(theta.size());
                g.lml_gradient(model_theta, kernels[m], ws[m], model_grad);
                model_grad(g.idx_mean()) = 0.0;
                *grad += model_grad;
            }
        }
        return value;
    };
    const bool first_is_warm = options.warm_start || options.random_restarts <= 0;
    Eigen::VectorXd best_theta;
    FitReport report = run_starts(evaluate, free, first.fit_starts(options), first.lower_bounds(),
                                  first.upper_bounds(), options, first_is_warm, best_theta);
    if (!std::isfinite(report.objective)) {
        std::ostringstream msg;
        msg << "GP fit_shared: no restart reached a finite objective (" << models.size()
            << " models, n = " << first.X_.rows() << ", d = " << first.dim_ << ")";
        throw NumericalError(msg.str());
    }
    report.log_marginal_likelihood = 0.0;
    for (GaussianProcess* g : models) {
        const double mean = g->theta_(g->idx_mean());
        g->theta_ = best_theta;
        g->theta_(g->idx_mean()) = mean;
        g->refactorize();
        g->fitted_ = true;
        report.log_marginal_likelihood += g->log_marginal_likelihood();
    }
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
}

// ---------------------------------------------------------------------------------------------
// posterior

namespace {
void check_points(const Eigen::MatrixXd& X, int dim, const char* where) {
    if (X.cols() != dim)
        throw InvalidInput(std::string("GP ") + where + ": points have " + std::to_string(X.cols()) +
                           " columns, the model has " + std::to_string(dim) + " dimensions");
    if (!X.allFinite()) throw InvalidInput(std::string("GP ") + where + ": points contain NaN or inf");
}
}  // namespace

Posterior GaussianProcess::posterior(const Eigen::MatrixXd& X, bool with_gradient) const {
    check_points(X, dim_, "posterior");
    const Eigen::Index q = X.rows(), n = X_.rows();
    const double s = y_scale_, s2 = y_scale_ * y_scale_;
    const Eigen::MatrixXd Zs = kernel_.transform_inputs(X);
    Posterior post;
    Eigen::MatrixXd Kss, Ks, V;
    kernel_.gram(Zs, Zs, Kss);
    post.mean = Eigen::VectorXd::Constant(q, mean_constant());
    if (n > 0) {
        kernel_.gram(Zs, Z_, Ks);  // q x n
        post.mean.noalias() += Ks * alpha_;
        V = Ks.transpose();
        L_.triangularView<Eigen::Lower>().solveInPlace(V);  // L^-1 K(X, X*)
        Kss.noalias() -= V.transpose() * V;                 // Eq. B of Morris et al.
    }
    post.covariance = 0.5 * (Kss + Kss.transpose()) * s2;
    post.covariance.diagonal() = post.covariance.diagonal().cwiseMax(0.0);
    post.mean = post.mean.array() * s + y_mean_;
    if (!with_gradient) return post;

    const auto d = static_cast<Eigen::Index>(dim_);
    post.dmean.resize(q, d);
    post.dcovariance.assign(static_cast<std::size_t>(q * d), Eigen::MatrixXd::Zero(q, q));
    Eigen::MatrixXd A;  // K^-1 K(X, X*), n x q
    if (n > 0) {
        A = V;
        L_.transpose().triangularView<Eigen::Upper>().solveInPlace(A);
    }
    Eigen::MatrixXd J, E, B;
    for (Eigen::Index i = 0; i < q; ++i) {
        kernel_.gradient_x(Zs.row(i), Zs, E);  // q x d: d k(x_i, x_l) / d x_i
        if (n > 0) {
            kernel_.gradient_x(Zs.row(i), Z_, J);  // n x d
            post.dmean.row(i) = (J.transpose() * alpha_).transpose() * s;
            B.noalias() = J.transpose() * A;  // d x q
        } else {
            post.dmean.row(i).setZero();
            B.setZero(d, q);
        }
        for (Eigen::Index j = 0; j < d; ++j) {
            Eigen::MatrixXd& dC = post.dcovariance[static_cast<std::size_t>(i * d + j)];
            const Eigen::RowVectorXd row = (E.col(j).transpose() - B.row(j)) * s2;
            dC.row(i) = row;
            dC.col(i) = row.transpose();
            dC(i, i) = -2.0 * B(j, i) * s2;  // d k(x,x)/dx = 0 for a stationary kernel
        }
    }
    return post;
}

MarginalPosterior GaussianProcess::marginal_posterior(const Eigen::MatrixXd& X, bool with_gradient) const {
    check_points(X, dim_, "marginal_posterior");
    const Eigen::Index q = X.rows(), n = X_.rows();
    const double s = y_scale_, s2 = y_scale_ * y_scale_;
    const Eigen::MatrixXd Zs = kernel_.transform_inputs(X);  // T applied once per call
    MarginalPosterior post;
    post.mean = Eigen::VectorXd::Constant(q, mean_constant());
    post.variance = Eigen::VectorXd::Constant(q, kernel_.outputscale());
    if (with_gradient) {
        post.dmean = Eigen::MatrixXd::Zero(q, dim_);
        post.dvariance = Eigen::MatrixXd::Zero(q, dim_);
    }
    if (n > 0) {
        // Blocks of 64 points keep the q x n buffers small (cache-resident, allocated once per call).
        constexpr Eigen::Index kBlock = 64;
        Eigen::MatrixXd Zb, Ks, V, J;
        for (Eigen::Index start = 0; start < q; start += kBlock) {
            const Eigen::Index m = std::min(kBlock, q - start);
            Zb = Zs.middleRows(start, m);
            kernel_.gram(Zb, Z_, Ks);  // m x n
            post.mean.segment(start, m).noalias() += Ks * alpha_;
            V = Ks.transpose();
            L_.triangularView<Eigen::Lower>().solveInPlace(V);  // L^-1 K(X, x*)
            post.variance.segment(start, m) -= V.colwise().squaredNorm().transpose();
            if (!with_gradient) continue;
            L_.transpose().triangularView<Eigen::Upper>().solveInPlace(V);  // now K^-1 K(X, x*)
            for (Eigen::Index i = 0; i < m; ++i) {
                kernel_.gradient_x(Zb.row(i), Z_, J);
                post.dmean.row(start + i).noalias() = s * (alpha_.transpose() * J);
                post.dvariance.row(start + i).noalias() = (-2.0 * s2) * (V.col(i).transpose() * J);
            }
        }
    }
    post.variance = post.variance.array().max(0.0) * s2;  // round-off below 0 is clipped
    post.mean = post.mean.array() * s + y_mean_;
    return post;
}

}  // namespace alignd::gp
