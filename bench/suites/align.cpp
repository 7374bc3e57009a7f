// Suite "align": alignd against its own ablations and the classical baselines on the benchmark
// problems of ../shared/bench/functions.md, with the same seeds for every method; plus the routing
// case and the ask() time at n = 128, d = 8.
//
// Options: --seeds N (default 20; --quick 3), --budget N (default 100; --quick 30),
//          --problems a,b,... --methods a,b,... (names as printed), --no-routing,
//          --no-ask-time / --ask-time (the ask-time case is left out of --quick unless asked for).
// Scoring: best-so-far of the noise-free fitness over the valid evaluations (noisy variants are
// optimized on noisy readings); normalized gap (f* - best) / (f* - f(centre)).
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <time.h>

#include "bench/bench.h"
#include "bench/problems/bench_problem.h"
#include "core/agent/agent.h"
#include "core/error.h"
#include "core/routing/route.h"
#include "core/sampling/sobol.h"
#include "core/sampling/uniform.h"

namespace alignd::bench {

namespace {

// CPU seconds of this thread: on a shared machine wall-clock times include waiting for a core.
double thread_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

enum class MethodKind { agent, sobol, random, nelder_mead, bobyqa };

struct Method {
    std::string name;
    MethodKind kind = MethodKind::agent;
    AgentOptions options;
    int q = 4;
};

std::vector<Method> all_methods() {
    std::vector<Method> m;
    Method def{"alignd", MethodKind::agent, {}, 4};
    def.options.kernel = KernelTransform::latent;
    def.options.composite = true;
    def.options.acquisition = AcquisitionKind::log_expected_improvement;
    m.push_back(def);
    Method qei = def;
    qei.name = "alignd-qei";
    qei.options.acquisition = AcquisitionKind::expected_improvement;
    m.push_back(qei);
    Method ard = def;
    ard.name = "alignd-ard";
    ard.options.kernel = KernelTransform::ard;
    m.push_back(ard);
    Method latent_only = def;
    latent_only.name = "alignd-latent-only";
    latent_only.options.kernel_selection = false;
    m.push_back(latent_only);
    Method single = def;
    single.name = "alignd-single";
    single.options.composite = false;
    m.push_back(single);
    Method no_tr = def;
    no_tr.name = "alignd-no-tr";
    no_tr.options.trust_region = false;
    m.push_back(no_tr);
    Method ei1 = def;
    ei1.name = "alignd-ei-q1";
    ei1.options.acquisition = AcquisitionKind::expected_improvement;
    ei1.q = 1;
    m.push_back(ei1);
    m.push_back({"sobol", MethodKind::sobol, {}, 1});
    m.push_back({"random", MethodKind::random, {}, 1});
    m.push_back({"nelder-mead", MethodKind::nelder_mead, {}, 1});
    m.push_back({"bobyqa", MethodKind::bobyqa, {}, 1});
    return m;
}

struct RunResult {
    std::vector<double> best;  // best-so-far true fitness after each evaluation (-inf before any valid)
    std::vector<double> ask_seconds;      // wall clock
    std::vector<double> ask_cpu_seconds;  // thread CPU
};

// Records evaluations and keeps the best-so-far curve.
struct Recorder {
    const BenchProblem& problem;
    std::uint64_t seed;
    int budget;
    RunResult result;
    double best = -std::numeric_limits<double>::infinity();

    BenchEvaluation evaluate(const std::vector<double>& x) {
        const std::uint64_t noise_seed = seed * 1000003u + static_cast<std::uint64_t>(result.best.size()) + 1;
        BenchEvaluation e = problem.evaluate(x, noise_seed);
        if (e.valid && std::isfinite(e.true_fitness)) best = std::max(best, e.true_fitness);
        result.best.push_back(best);
        return e;
    }
    bool done() const { return static_cast<int>(result.best.size()) >= budget; }
};

Problem single_output(const Problem& composite) {
    Problem p = composite;
    Objective f;
    f.name = "fitness";
    p.objectives = {f};
    p.fitness.reset();
    return p;
}

RunResult run_agent(const BenchProblem& bp, const Method& m, std::uint64_t seed, int budget) {
    Recorder rec{bp, seed, budget, {}};
    AgentOptions o = m.options;
    o.seed = seed;
    o.stop.max_evaluations = budget;
    const Problem composite = bp.problem();
    const Problem problem = o.composite ? composite : single_output(composite);
    Agent agent(problem, o, bp.centre());
    while (!rec.done()) {
        const int q = std::min(m.q, budget - static_cast<int>(rec.result.best.size()));
        const auto t0 = Clock::now();
        const double c0 = thread_cpu_seconds();
        const auto points = agent.ask(q);
        const double dt = seconds_since(t0), dc = thread_cpu_seconds() - c0;
        if (!agent.last_ask().initial_design) {
            rec.result.ask_seconds.push_back(dt);
            rec.result.ask_cpu_seconds.push_back(dc);
        }
        std::vector<Observation> batch;
        for (const auto& x : points) {
            const BenchEvaluation e = rec.evaluate(x);
            Observation obs;
            obs.x = x;
            obs.valid = e.valid;
            obs.reason = e.reason;
            if (e.valid) {
                if (o.composite)
                    obs.outputs = e.outputs;
                else
                    obs.outputs["fitness"] = e.fitness;
            }
            batch.push_back(std::move(obs));
        }
        agent.tell(batch);
    }
    return rec.result;
}

std::vector<double> to_box(const Problem& p, const Eigen::RowVectorXd& u) {
    std::vector<double> x;
    for (int j = 0; j < p.num_dofs(); ++j)
        x.push_back(p.dofs[j].lower + u(j) * (p.dofs[j].upper - p.dofs[j].lower));
    return x;
}

RunResult run_space_filling(const BenchProblem& bp, bool sobol, std::uint64_t seed, int budget) {
    Recorder rec{bp, seed, budget, {}};
    const Problem p = bp.problem();
    const Eigen::MatrixXd u =
        sobol ? sampling::sobol(budget, p.num_dofs(), seed) : sampling::uniform(budget, p.num_dofs(), seed);
    for (int i = 0; i < budget; ++i) rec.evaluate(to_box(p, u.row(i)));
    return rec.result;
}

struct NloptState {
    Recorder* rec;
    double worst = 0.0;
    bool any = false;
};

double nlopt_objective(const std::vector<double>& x, std::vector<double>&, void* data) {
    auto* s = static_cast<NloptState*>(data);
    if (s->rec->done()) throw nlopt::forced_stop();
    const BenchEvaluation e = s->rec->evaluate(x);
    if (!e.valid) return s->any ? s->worst - 1.0 : -100.0;  // a lost beam reads as worse than anything seen
    s->worst = s->any ? std::min(s->worst, e.fitness) : e.fitness;
    s->any = true;
    return e.fitness;
}

// Local derivative-free optimizers from the centre, restarted from uniform random points when they
// converge before the budget is spent.
RunResult run_nlopt(const BenchProblem& bp, nlopt::algorithm algorithm, std::uint64_t seed, int budget) {
    Recorder rec{bp, seed, budget, {}};
    const Problem p = bp.problem();
    const int d = p.num_dofs();
    std::vector<double> lo, hi, step;
    for (const auto& dof : p.dofs) {
        lo.push_back(dof.lower);
        hi.push_back(dof.upper);
        step.push_back(0.25 * (dof.upper - dof.lower));
    }
    NloptState state{&rec};
    std::vector<double> x = bp.centre();
    std::mt19937_64 rng(seed);
    for (int restart = 0; !rec.done(); ++restart) {
        nlopt::opt opt(algorithm, static_cast<unsigned>(d));
        opt.set_lower_bounds(lo);
        opt.set_upper_bounds(hi);
        opt.set_initial_step(step);
        opt.set_max_objective(nlopt_objective, &state);
        opt.set_maxeval(budget - static_cast<int>(rec.result.best.size()));
        opt.set_xtol_rel(1e-6);
        double f = 0.0;
        try {
            opt.optimize(x, f);
        } catch (const std::exception&) {
            // forced stop at the budget, or round-off: either way the recorder holds the evaluations
        }
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int j = 0; j < d; ++j) x[j] = lo[j] + u(rng) * (hi[j] - lo[j]);
        if (restart > 1000) break;
    }
    while (!rec.done()) rec.evaluate(bp.centre());  // unreachable in practice; keeps curves full
    return rec.result;
}

RunResult run_method(const BenchProblem& bp, const Method& m, std::uint64_t seed, int budget) {
    switch (m.kind) {
        case MethodKind::agent:
            return run_agent(bp, m, seed, budget);
        case MethodKind::sobol:
            return run_space_filling(bp, true, seed, budget);
        case MethodKind::random:
            return run_space_filling(bp, false, seed, budget);
        case MethodKind::nelder_mead:
            return run_nlopt(bp, nlopt::LN_NELDERMEAD, seed, budget);
        case MethodKind::bobyqa:
            return run_nlopt(bp, nlopt::LN_BOBYQA, seed, budget);
    }
    return {};
}

// Quantile with linear interpolation of sorted values.
double quantile(std::vector<double> v, double p) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const double pos = p * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(pos);
    if (i + 1 >= v.size()) return v.back();
    const double a = v[i], b = v[i + 1];
    if (std::isinf(a) || std::isinf(b)) return pos - static_cast<double>(i) < 0.5 ? a : b;
    return a + (pos - static_cast<double>(i)) * (b - a);
}

std::string json_number(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream os;
    os.precision(6);
    os << v;
    return os.str();
}

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

void report(const BenchProblem& bp, const Method& m, const std::vector<RunResult>& runs, int budget) {
    JsonLine line("align", bp.name() + "/" + m.name);
    line.add("problem", bp.name()).add("method", m.name).add("seeds", static_cast<int>(runs.size()));
    line.add("budget", budget).add("optimum", bp.optimum()).add("q", m.q);
    std::string best = "{";
    bool first = true;
    for (int n : {10, 20, 30, 50, 75, 100}) {
        if (n > budget) continue;
        std::vector<double> v;
        for (const auto& r : runs) v.push_back(r.best[static_cast<std::size_t>(n - 1)]);
        best += (first ? "\"" : ",\"") + std::to_string(n) +
                "\":{\"median\":" + json_number(quantile(v, 0.5)) +
                ",\"q25\":" + json_number(quantile(v, 0.25)) + ",\"q75\":" + json_number(quantile(v, 0.75)) +
                ",\"gap_median\":" + json_number(bp.normalized_gap(quantile(v, 0.5))) + "}";
        first = false;
    }
    line.add_raw("best_so_far", best + "}");
    for (double thr : {0.05, 0.01}) {
        std::vector<double> evals;
        int reached = 0;
        for (const auto& r : runs) {
            double e = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < r.best.size(); ++i)
                if (std::isfinite(r.best[i]) && bp.normalized_gap(r.best[i]) <= thr) {
                    e = static_cast<double>(i + 1);
                    break;
                }
            reached += std::isfinite(e) ? 1 : 0;
            evals.push_back(e);
        }
        const std::string key = thr == 0.05 ? "0.05" : "0.01";
        line.add_raw("evals_to_gap_" + key + "_median", json_number(quantile(evals, 0.5)));
        line.add("reached_gap_" + key, reached);
    }
    std::vector<double> asks;
    for (const auto& r : runs) asks.insert(asks.end(), r.ask_seconds.begin(), r.ask_seconds.end());
    if (!asks.empty()) line.add("ask_ms_median", 1e3 * quantile(asks, 0.5));
    std::vector<double> cpu;
    for (const auto& r : runs) cpu.insert(cpu.end(), r.ask_cpu_seconds.begin(), r.ask_cpu_seconds.end());
    if (!cpu.empty()) line.add("ask_cpu_ms_median", 1e3 * quantile(cpu, 0.5));
    line.print();
}

void routing_case(bool quick) {
    const int d = 8, n = 8;
    const int batches = quick ? 40 : 200;
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(-1.0, 1.0), speed(0.2, 2.0);
    routing::MotionModel motion = routing::MotionModel::uniform(d, 1.0, 4.0, 0.2);
    for (int i = 0; i < d; ++i) motion.speed(i) = speed(rng);
    std::vector<double> given_t, routed_t;
    double max_diff_brute = 0.0;
    int brute_instances = 0;
    double route_us = 0.0;
    for (int b = 0; b < batches; ++b) {
        Eigen::MatrixXd P(n, d);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < d; ++j) P(i, j) = u(rng);
        const Eigen::VectorXd start = Eigen::VectorXd::Zero(d);
        std::vector<int> given(n);
        std::iota(given.begin(), given.end(), 0);
        const auto t0 = Clock::now();
        const std::vector<int> order = routing::route(P, start, motion);
        route_us += 1e6 * seconds_since(t0);
        given_t.push_back(routing::path_time(motion, start, P, given));
        routed_t.push_back(routing::path_time(motion, start, P, order));
        if (b < (quick ? 3 : 20)) {
            double brute = std::numeric_limits<double>::infinity();
            std::vector<int> perm = given;
            do brute = std::min(brute, routing::path_time(motion, start, P, perm));
            while (std::next_permutation(perm.begin(), perm.end()));
            max_diff_brute = std::max(max_diff_brute, std::abs(brute - routed_t.back()));
            ++brute_instances;
        }
    }
    const double sum_given = std::accumulate(given_t.begin(), given_t.end(), 0.0);
    const double sum_routed = std::accumulate(routed_t.begin(), routed_t.end(), 0.0);
    JsonLine("align", "routing/8x8d")
        .add("batches", batches)
        .add("points", n)
        .add("dims", d)
        .add("given_order_s_mean", sum_given / batches)
        .add("routed_s_mean", sum_routed / batches)
        .add("routed_over_given", sum_routed / sum_given)
        .add("route_us_mean", route_us / batches)
        .add("brute_force_instances", brute_instances)
        .add("exact_minus_brute_force_max_s", max_diff_brute)
        .add("exact_equals_brute_force", max_diff_brute < 1e-9)
        .print();
}

void ask_time_case(bool quick) {
    const auto bp = make_bench_problem("b8");
    const int n = 128;
    for (int q : {1, 4}) {
        AgentOptions o;
        o.initial_points = n;
        o.stop.max_evaluations = 0;
        Agent agent(bp->problem(), o, bp->centre());
        std::vector<Observation> batch;
        for (const auto& x : agent.ask(n)) {
            const BenchEvaluation e = bp->evaluate(x, 1);
            Observation obs;
            obs.x = x;
            obs.valid = e.valid;
            obs.outputs = e.outputs;
            batch.push_back(obs);
        }
        const auto t_tell = Clock::now();
        agent.tell(batch);
        const double tell_s = seconds_since(t_tell);
        std::vector<double> t, c;
        for (int r = 0; r < (quick ? 2 : 5); ++r) {
            const auto t0 = Clock::now();
            const double c0 = thread_cpu_seconds();
            agent.ask(q);
            t.push_back(seconds_since(t0));
            c.push_back(thread_cpu_seconds() - c0);
        }
        int valid = 0;
        for (const auto& h : agent.history()) valid += h.valid ? 1 : 0;
        JsonLine("align", "ask_time/b8/n128/q" + std::to_string(q))
            .add("n", n)
            .add("valid", valid)
            .add("d", 8)
            .add("q", q)
            .add("ask_ms_median", 1e3 * quantile(t, 0.5))
            .add("ask_cpu_ms_median", 1e3 * quantile(c, 0.5))
            .add("first_tell_fit_ms", 1e3 * tell_s)
            .add("target_ms", 50.0)
            .print();
    }
}

}  // namespace

void bench_align(const Args& args) {
    int seeds = args.quick ? 3 : 20;
    int budget = args.quick ? 30 : 100;
    std::vector<std::string> problems =
        args.quick ? std::vector<std::string>{"himmelblau", "b4"} : std::vector<std::string>{};
    std::vector<std::string> methods;
    bool routing = true, ask_time = !args.quick;
    for (std::size_t i = 0; i < args.rest.size(); ++i) {
        const std::string& a = args.rest[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= args.rest.size()) throw InvalidInput("option " + a + " needs a value");
            return args.rest[++i];
        };
        if (a == "--seeds")
            seeds = std::stoi(next());
        else if (a == "--budget")
            budget = std::stoi(next());
        else if (a == "--problems")
            problems = split(next());
        else if (a == "--methods")
            methods = split(next());
        else if (a == "--no-routing")
            routing = false;
        else if (a == "--no-ask-time")
            ask_time = false;
        else if (a == "--ask-time")
            ask_time = true;
        else
            throw InvalidInput("unknown option '" + a + "' for suite align");
    }
    if (problems.empty())
        for (const auto& e : bench_problems()) problems.push_back(e.name);
    if (problems.size() == 1 && problems[0] == "none") problems.clear();
    if (routing) routing_case(args.quick);
    if (ask_time) ask_time_case(args.quick);
    for (const auto& name : problems) {
        const auto bp = make_bench_problem(name);
        for (const Method& m : all_methods()) {
            if (!methods.empty() && std::find(methods.begin(), methods.end(), m.name) == methods.end())
                continue;
            std::vector<RunResult> runs;
            for (int s = 0; s < seeds; ++s)
                runs.push_back(run_method(*bp, m, static_cast<std::uint64_t>(s + 1), budget));
            report(*bp, m, runs, budget);
        }
    }
}

}  // namespace alignd::bench
