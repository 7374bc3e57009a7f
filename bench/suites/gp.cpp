// Suite "gp": the Gaussian-process engine. One line per (kernel, transform, d, n): cold fit with the
// default restarts, warm refit after one more observation, marginal prediction (mean and variance)
// per point in batches of 1024, and one evaluation of the penalized LML with its gradient through
// the public API (lml_grad_*, which allocates its n x n workspace per call; inside a fit the
// workspace is reused, fit_eval_cpu_us is the cost per objective evaluation there).
// Targets (issue 3), one thread, latent Matern-5/2, d = 8, n = 128: refit < 30 ms, fit < 150 ms,
// predict < 10 us per point.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "core/gp/gp.h"
#include "core/sampling/sobol.h"

namespace alignd::bench {

namespace {

// Medians of wall-clock and thread-CPU seconds of fn() over the same runs. The machine is shared, so
// wall-clock (the *_ms and *_us fields) includes time spent waiting for a core; the *_cpu fields
// do not (one thread: Eigen is not built with OpenMP here).
struct Timing {
    double wall = 0.0, cpu = 0.0;
};
double thread_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
Timing measure(const std::function<void()>& fn, int repeats) {
    std::vector<double> wall, cpu;
    for (int i = 0; i < repeats; ++i) {
        const auto w0 = Clock::now();
        const double c0 = thread_cpu_seconds();
        fn();
        cpu.push_back(thread_cpu_seconds() - c0);
        wall.push_back(seconds_since(w0));
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

// A smooth test function with one coupled pair of axes (as a beamline pitch/translation pair).
Eigen::VectorXd objective(const Eigen::MatrixXd& X) {
    Eigen::VectorXd y(X.rows());
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
        const double z = 0.8 * (X(i, 0) - 0.5) + 0.6 * (X(i, 1) - 0.5);
        double v = std::sin(6.0 * z) - 2.0 * z * z;
        for (Eigen::Index j = 2; j < X.cols(); ++j) v -= 0.5 * (X(i, j) - 0.4) * (X(i, j) - 0.4);
        y(i) = v + 0.01 * std::sin(1000.0 * static_cast<double>(i));  // deterministic small noise
    }
    return y;
}

void run_case(kernel::Radial radial, kernel::TransformKind transform, int d, int n, bool quick) {
    gp::GPOptions opt;
    opt.kernel.radial = radial;
    opt.kernel.transform = transform;
    const Eigen::MatrixXd Xall = sampling::sobol(n + 1, d, 11);
    const Eigen::VectorXd yall = objective(Xall);
    const Eigen::MatrixXd X = Xall.topRows(n);
    const Eigen::VectorXd y = yall.head(n);
    const Eigen::MatrixXd Xq = sampling::sobol(1024, d, 12);

    const int reps = quick ? 1 : (n <= 128 ? 3 : 1);
    gp::FitReport cold;
    gp::GaussianProcess fitted(d, opt);
    const Timing fit_s = measure(
        [&] {
            gp::GaussianProcess model(d, opt);
            model.set_data(X, y);
            cold = model.fit(gp::FitOptions{});
            fitted = model;
        },
        reps);

    gp::FitOptions warm;
    warm.random_restarts = 0;
    gp::FitReport refit;
    const Timing refit_s = measure(
        [&] {
            gp::GaussianProcess model = fitted;
            model.add_observations(Xall.bottomRows(1), yall.tail(1));
            refit = model.fit(warm);
        },
        reps + 2);

    double sink = 0.0;
    const Timing predict_s = measure(
        [&] {
            const MarginalPosterior m = fitted.marginal_posterior(Xq);
            sink += m.mean(0) + m.variance(0);
        },
        quick ? 3 : 7);
    Eigen::VectorXd grad;
    const int grad_loops = n <= 128 ? 10 : 2;
    const Timing grad_s = measure(
        [&] {
            for (int i = 0; i < grad_loops; ++i) sink += fitted.objective(&grad);
        },
        quick ? 3 : 5);

    JsonLine("gp", kernel::to_string(radial) + "_" + kernel::to_string(transform) + "_d" + std::to_string(d) +
                       "_n" + std::to_string(n))
        .add("kernel", kernel::to_string(radial))
        .add("transform", kernel::to_string(transform))
        .add("d", d)
        .add("n", n)
        .add("hyperparameters", fitted.num_hyperparameters())
        .add("fit_ms", fit_s.wall * 1e3)
        .add("fit_cpu_ms", fit_s.cpu * 1e3)
        .add("fit_evaluations", cold.total_evaluations)
        .add("fit_eval_cpu_us", fit_s.cpu * 1e6 / std::max(1, cold.total_evaluations))
        .add("fit_winning_restart", cold.winning_restart)
        .add("refit_ms", refit_s.wall * 1e3)
        .add("refit_cpu_ms", refit_s.cpu * 1e3)
        .add("refit_evaluations", refit.total_evaluations)
        .add("predict_us", predict_s.wall * 1e6 / 1024.0)
        .add("predict_cpu_us", predict_s.cpu * 1e6 / 1024.0)
        .add("lml_grad_us", grad_s.wall * 1e6 / grad_loops)
        .add("lml_grad_cpu_us", grad_s.cpu * 1e6 / grad_loops)
        .add("objective", cold.objective)
        .add("finite", std::isfinite(sink))
        .print();
}

}  // namespace

void bench_gp(const Args& args) {
    using kernel::Radial;
    using kernel::TransformKind;
    if (args.quick) {
        for (int d : {2, 8})
            for (int n : {16, 128}) run_case(Radial::matern52, TransformKind::latent, d, n, true);
        run_case(Radial::matern52, TransformKind::ard, 8, 128, true);
        return;
    }
    for (TransformKind t : {TransformKind::latent, TransformKind::ard, TransformKind::isotropic})
        for (int d : {2, 4, 8})
            for (int n : {16, 32, 64, 128, 256, 512}) run_case(Radial::matern52, t, d, n, false);
    for (Radial r : {Radial::matern12, Radial::matern32, Radial::rbf})
        for (TransformKind t : {TransformKind::latent, TransformKind::ard}) run_case(r, t, 8, 128, false);
}

}  // namespace alignd::bench
