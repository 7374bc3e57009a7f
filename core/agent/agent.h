// The ask/tell loop of paper section 2 (estimate the posterior, maximize the acquisition, sample)
// with the beamline concerns of section 4: validity, composite objectives, routing by move time.
//
// Points cross this API in DOF units (EGU), as vectors ordered like Problem::dofs or as
// name -> value maps. The agent knows nothing of EPICS; it needs no clock but the one it is given.
//
// Resuming a run: construct an Agent with the same Problem, AgentOptions (seed included) and
// starting position, then replay the journal through tell() in its original order (batch numbers
// preserved) before the first ask(). The initial design is a deterministic function of the seed
// and the starting position, and ask() skips the first num_observations() points of it, so
// replaying observations never repeats initial sampling: after a full initial design has been
// replayed ask() goes straight to Bayesian optimization.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/agent/problem.h"

namespace alignd {

using NamedPoint = std::map<std::string, double>;

enum class AcquisitionKind {
    expected_improvement,        // analytic EI (q = 1) / qEI
    log_expected_improvement,    // analytic log-EI (q = 1) / qLogEI (the default)
    probability_of_improvement,  // PI / qPI
    upper_confidence_bound,      // UCB / qUCB, beta = AgentOptions::ucb_beta
    expected_mean,               // EM / qEM: pure exploitation
};

// How a batch of q > 1 points is chosen.
enum class BatchStrategy {
    joint,              // one Monte-Carlo acquisition over all q points, optimized jointly (q d variables)
    sequential_greedy,  // q one-point optimizations; point k maximizes the joint Monte-Carlo value of
                        // [points already chosen; x] (pending points, BoTorch's sequential mode)
    kriging_believer    // q one-point optimizations of the analytic acquisition on models conditioned
                        // on fantasies (the posterior mean) at the points already chosen
};

enum class KernelTransform { latent, ard, isotropic };

enum class StopReason { none, max_evaluations, wall_clock, plateau, exhausted_acquisition };
const char* to_string(StopReason r);

struct StopRules {
    int max_evaluations = 100;  // 0 disables
    double wall_clock_s = 0.0;  // 0 disables; measured from construction with AgentOptions::clock
    // Plateau: the best observed fitness improved by less than plateau_tolerance over the last
    // plateau_batches batches (0 disables).
    int plateau_batches = 0;
    double plateau_tolerance = 1e-3;
    // Exhausted acquisition: the analytic EI of the fitness at the best proposed point stayed below
    // exhausted_fraction * (fitness noise standard deviation) for exhausted_batches asks (0 disables).
    int exhausted_batches = 0;
    double exhausted_fraction = 0.1;
};

struct AgentOptions {
    // Initialization (in this order): the current position (if current_position_first), the
    // operator's points (DOF units, full vectors ordered like Problem::dofs), then scrambled Sobol
    // points in the search box up to initial_points in total (0 means 2 * active DOFs).
    int initial_points = 0;
    bool current_position_first = true;
    std::vector<std::vector<double>> operator_points;

    AcquisitionKind acquisition = AcquisitionKind::log_expected_improvement;
    BatchStrategy batch_strategy = BatchStrategy::joint;
    double ucb_beta = 4.0;
    int mc_samples = 256;       // quasi-random normal base samples per output (fixed per ask)
    int raw_candidates = 1024;  // Sobol candidate points before gradient ascent (raw_candidates / q batches)
    int restarts = 8;           // best raw candidates used as L-BFGS starts
    bool cost_aware = false;    // EI per second of travel (Snoek et al. 2012); applies to asks of q = 1
                                // with EI or log-EI on a Gaussian fitness (others ignore it)
    bool route = true;          // order each batch by least total move time

    // Optional restrictions of the search box (in DOF units, per DOF ordered like Problem::dofs).
    std::vector<double> max_step;  // empty: none; else |x - current| <= max_step[i] per DOF
    // Box around the best point, x1.5 after a batch that improved the best observation, x0.7
    // otherwise (TuRBO, Eriksson et al. 2019). On by default: measured on B8 and Hartmann-6 it
    // reaches better points at 50 and 100 evaluations than the global search (docs/agent.md).
    bool trust_region = true;
    double trust_region_initial = 0.4;  // edge length, fraction of the search range
    double trust_region_min = 0.02;

    // Models.
    KernelTransform kernel = KernelTransform::latent;
    // With the latent kernel: also fit each GP's S = 0 restriction (ARD) and use, per output and
    // refit, the one with the better leave-one-out prediction, so that rotations are learned only
    // where the data support them (docs/agent.md).
    bool kernel_selection = true;
    bool composite = true;  // one GP per output; false models the fitness directly (single output)
    int refit_every = 1;    // hyperparameters refit (warm start) at every k-th tell; others only condition
    int fit_restarts = 1;   // random restarts of each hyperparameter fit besides the warm start

    StopRules stop;
    std::uint64_t seed = 1;
    // Seconds on a monotonic clock; default std::chrono::steady_clock. Injected by tests.
    std::function<double()> clock;
};

// One reading given to tell(): where the motors actually were (readbacks, not setpoints), every
// raw output by objective name (untransformed), and the validity label with its reason.
struct Observation {
    std::vector<double> x;                  // DOF units, ordered like Problem::dofs
    std::map<std::string, double> outputs;  // may be empty when !valid
    bool valid = true;
    std::string reason;  // why invalid (or a note); free text for the journal
    int batch = -1;      // batch index; -1: the agent's current batch
    double time = -1.0;  // seconds; -1: stamped with the agent's clock
};

// Builds an Observation from named readbacks; throws InvalidInput for an unknown or missing DOF.
Observation make_observation(const Problem& problem, const NamedPoint& readbacks,
                             std::map<std::string, double> outputs, bool valid, std::string reason = {});

struct HistoryEntry {
    int index = 0;  // 0-based order of tell()
    int batch = 0;
    double time = 0.0;
    std::vector<double> x;  // DOF units, every DOF (inactive ones included)
    std::map<std::string, double> outputs;
    bool valid = true;
    std::string reason;
    double fitness = 0.0;  // computed from the outputs; NaN when invalid
};

struct BestPoint {
    std::vector<double> x;        // DOF units
    double fitness = 0.0;         // observed fitness at x
    double posterior_mean = 0.0;  // fitness under the models at x (equals fitness for best_observed
                                  // before any model exists)
    int index = -1;               // history index, -1 when nothing valid was observed
};

struct ConvergenceStatus {
    bool converged = false;
    StopReason reason = StopReason::none;
    std::string message;  // one line for operators
};

// Diagnostics of the last ask().
struct AskReport {
    bool initial_design = false;
    double acquisition_value = 0.0;         // best acquisition value found (log units for log acquisitions)
    double max_expected_improvement = 0.0;  // analytic EI of the fitness at the best proposed point
    double seconds = 0.0;
    double route_seconds_given = 0.0;   // move time in proposal order
    double route_seconds_routed = 0.0;  // move time after routing
    bool fallback = false;              // the models failed numerically; the batch is quasi-random
    std::string note;                   // why (the error's message) when fallback
};

// One GP's hyperparameters after a refit (log marginal likelihood fit, GPML Eq. 5.8).
struct ModelHyperparameters {
    std::string model;               // objective name, "fitness" (single output), "validity/class<c>"
    std::vector<std::string> names;  // GaussianProcess::hyperparameter_names()
    std::vector<double> values;      // the same order
    double objective = 0.0;          // penalized objective at the fit, log p(y|theta) + log p(theta)
    double log_marginal_likelihood = 0.0;
    int observations = 0;  // points the GP was fitted on
};

// The models after the last tell() that refit any hyperparameters.
struct RefitReport {
    int count = 0;         // refits so far; 0: none yet. Changes exactly when a new refit happened
    int tell = 0;          // 1-based tell() that refit
    int batch = -1;        // the last batch index of that tell
    int observations = 0;  // observations recorded when it refit (valid or not)
    std::vector<ModelHyperparameters> models;  // only the GPs refit by that tell
};

class Agent {
public:
    // Throws InvalidInput when the problem or options are inconsistent (names, bounds, sizes).
    Agent(Problem problem, AgentOptions options, std::vector<double> current_position);
    ~Agent();
    Agent(Agent&&) noexcept;
    Agent& operator=(Agent&&) noexcept;

    const Problem& problem() const;
    const AgentOptions& options() const;

    // q points to measure next, in DOF units, routed from the current position. Never throws for a
    // numerical failure of the models: it falls back to quasi-random points and says so in
    // last_ask().
    std::vector<std::vector<double>> ask(int q);
    std::vector<NamedPoint> ask_named(int q);
    const AskReport& last_ask() const;
    // Hyperparameters of the models refit by the latest refitting tell() (count 0 before any).
    const RefitReport& last_refit() const;

    // Adds observations (one batch), refits the models as AgentOptions::refit_every says and
    // moves the current position to the last readback. Throws InvalidInput for a wrong size, a
    // NaN readback or a missing output of a valid observation; nothing is recorded then.
    void tell(const std::vector<Observation>& batch);
    void tell(const Observation& one) { tell(std::vector<Observation>{one}); }

    // Where the motors are now (DOF units); inactive DOFs are held here.
    void set_current_position(std::vector<double> x);
    const std::vector<double>& current_position() const;

    ConvergenceStatus converged() const;

    // Best observed point under the posterior mean of the fitness (robust to a lucky noisy sample).
    BestPoint best() const;
    // Best raw observation.
    BestPoint best_observed() const;

    int num_observations() const;
    int num_batches() const;
    const std::vector<HistoryEntry>& history() const;
    // Every observation, one row per tell: index, batch, time, DOFs, outputs, valid, reason, fitness.
    std::string history_csv() const;
    std::string history_json() const;  // a JSON array of objects

    // The fitness of raw outputs (NaN when an output is missing or a log argument non-positive).
    double fitness_of(const std::map<std::string, double>& outputs) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace alignd
