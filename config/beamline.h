// The beamline definition: what an operator writes in one YAML file (docs/config.md), validated
// as a whole before anything moves. load() returns a Beamline or throws one ConfigError holding
// every problem found, each with file:line:column and a sentence saying what to do.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "config/expression.h"
#include "config/source.h"
#include "core/imaging/options.h"

namespace alignd::config {

struct Interval {
    double lo = 0;
    double hi = 0;
    bool contains(double v) const { return lo <= v && v <= hi; }
    bool contains(const Interval& o) const { return lo <= o.lo && o.hi <= hi; }
};

// Which side a DOF approaches its setpoint from: a move against this direction overshoots by
// the backlash and comes back, so every arrival takes up the gear play the same way.
enum class Approach { positive, negative };

struct Dof {
    std::string name;
    std::string motor;     // motor record name (VAL, RBV, DMOV, HLM, LLM, VELO, ... are its fields)
    std::string setpoint;  // explicit PVs, when there is no motor record: setpoint and readback
    std::string readback;  // (readback defaults to the setpoint)
    Interval search;       // where the optimizer may look, in `units`
    Interval limits;       // hard safety limits, never exceeded; search lies inside
    std::string units;
    bool active = true;  // inactive DOFs keep their position and are not optimized
    std::string group;   // latent coupling group (kernel block); empty: the DOF is its own group
    double backlash = 0;
    Approach approach = Approach::positive;
    std::optional<double> max_step;   // largest single move, in units; none: unlimited
    std::optional<double> tolerance;  // arrival tolerance; none: the motor record's RDBD
    double settle = 0;                // seconds to wait after arrival
    std::optional<double> speed;      // units/s for move-time routing; none: the motor's VELO (or 1)
    Location where;

    bool has_motor_record() const { return !motor.empty(); }
    std::string setpoint_pv() const { return has_motor_record() ? motor + ".VAL" : setpoint; }
    std::string readback_pv() const {
        return has_motor_record() ? motor + ".RBV" : (readback.empty() ? setpoint : readback);
    }
};

// The PVs of an areaDetector-style camera, resolved from a prefix or given one by one.
struct CameraPvs {
    std::string array;      // the image waveform (NDStdArrays plugin ArrayData)
    std::string width;      // ArraySize0_RBV
    std::string height;     // ArraySize1_RBV
    std::string data_type;  // DataType_RBV
    std::string acquire;    // Acquire
    std::string counter;    // ArrayCounter_RBV (empty when not available)
};

struct Roi {
    int x = 0, y = 0, width = 0, height = 0;  // pixels; x, y of the top-left corner
};

struct Camera {
    std::string name;
    std::string prefix;  // the areaDetector IOC prefix, when given
    CameraPvs pvs;
    std::optional<Roi> roi;
    std::string dark;  // a dark frame image file (absolute path), or empty
    int average = 1;   // frames averaged per measurement
    // The image analysis (docs/imaging.md): its `analysis:` keys, the ROI above and the label
    // effects of `validity.labels` folded in.
    imaging::AnalysisOptions analysis;
    Location where;
};

struct ScalarDetector {
    std::string name;
    std::string pv;
    std::string units;
    int average = 1;  // readings averaged per measurement
    Location where;
};

enum class Transform { none, log };

struct Target {
    enum class Kind { maximize, minimize, interval, none } kind = Kind::maximize;
    Interval interval;  // for Kind::interval: the band the output should sit in
};

// Target::Kind::interval is an outcome constraint modelled by its own GP (the acquisition is
// weighted by the probability of lying inside); `constraint` is a hard rule: a measurement whose
// value falls outside is invalid and teaches the validity classifier. Both in raw units.
struct Objective {
    std::string name;
    Expression from;  // what it is computed from (a camera output, a scalar detector, arithmetic)
    Transform transform = Transform::none;
    Target target;
    double weight = 1;
    std::optional<Interval> constraint;
    Location where;
};

// The beam statistics a camera detector provides: the names after "camera." in `from:`
// (imaging::BeamStats fields).
const std::vector<std::string>& camera_outputs();

struct Validity {
    std::optional<double> min_flux;  // below this flux (counts, any camera), a measurement is invalid
    bool model = true;               // learn validity with the classifier and weight acquisition by it
};

struct Control {
    std::vector<std::string> write_hosts;  // hosts allowed to write the daemon's control PVs
    std::string trigger;                   // an external trigger PV, used instead of ${prefix}Start
};

enum class AfterConvergence { best, start, stay };

// The optimizer's settings as the file gives them; to_agent_options() (config/problem.h) turns
// them into core's AgentOptions. Defaults are AgentOptions' own.
struct AgentSettings {
    int init_points = 0;                                 // 0: twice the number of active DOFs
    bool current_first = true;                           // the starting position is the first point
    std::vector<std::map<std::string, double>> init_at;  // the operator's points, by active DOF
    std::string acquisition = "logei";                   // ei, logei, pi, ucb, em
    double beta = 4.0;                                   // UCB exploration weight
    int batch = 1;                                       // points per ask
    std::string batch_strategy = "joint";                // joint, sequential_greedy, kriging_believer
    std::string kernel = "latent";                       // latent, ard, isotropic
    bool kernel_selection = true;                        // latent: also fit S = 0, keep the better predictor
    bool route = true;                                   // order each batch by least move time
    bool cost_aware = false;                             // EI per second of travel
    bool trust_region = true;   // a box around the best point that grows and shrinks, as core's default
    int refit_every = 1;        // hyperparameters refit at every k-th tell; the others only condition
    int fit_restarts = 1;       // random restarts of each refit besides the warm start (0: warm start only)
    int raw_candidates = 1024;  // quasi-random points scored before gradient ascent, per ask
    int acquisition_restarts = 8;  // best raw candidates refined by L-BFGS
    int max_evaluations = 100;
    double wall_clock = 0;    // seconds; 0: no limit
    int plateau_batches = 0;  // 0: no plateau rule
    double plateau_tolerance = 1e-3;
    int exhausted_batches = 0;  // 0: no exhausted-acquisition rule
    double exhausted_fraction = 0.1;
    std::uint64_t seed = 1;
    AfterConvergence after = AfterConvergence::best;
};

// The acquisition functions `agent.acquisition` may name.
const std::vector<std::string>& acquisition_names();

struct Beamline {
    std::string name;
    std::string prefix;  // the daemon's own PV prefix
    Control control;
    std::vector<Dof> dofs;
    std::vector<Camera> cameras;
    std::vector<ScalarDetector> scalars;
    std::vector<Objective> objectives;
    Validity validity;
    AgentSettings agent;
    std::string data_dir = "alignd-data";
    std::string file;  // the file it was read from
    // Every file it was built from, byte for byte: `file` first, then each include: as read.
    std::vector<SourceFile> sources;

    const Dof* dof(const std::string& name) const;
    const Camera* camera(const std::string& name) const;
    const ScalarDetector* scalar(const std::string& name) const;
    const Objective* objective(const std::string& name) const;
};

struct LoadOptions {
    // What must be present: the full daemon needs PVs and detectors; ask-tell needs only
    // dofs, objectives and agent (PVs, when present, are still checked).
    enum class Mode { daemon, ask_tell } mode = Mode::daemon;
    std::map<std::string, std::string> macros;  // -m NAME=VALUE, first in precedence
    // The environment, second in precedence; from_env() uses the process environment.
    std::function<std::optional<std::string>(const std::string&)> environment;
    static LoadOptions from_env();
};

Beamline load_file(const std::string& path, const LoadOptions& options);
Beamline load_text(const std::string& text, const std::string& file, const LoadOptions& options);

// Parses "-m NAME=VALUE[,NAME2=VALUE2]" arguments; throws InvalidInput on a malformed one.
void parse_macro_argument(const std::string& arg, std::map<std::string, std::string>& macros);

// One measurement judged by the file's rules: every objective's raw value and the validity.
struct Assessment {
    std::map<std::string, double> values;  // objective name -> raw (untransformed) value
    bool valid = true;
    std::string reason;  // why invalid, one clause per broken rule
};

// The value of every objective for one measurement: `outputs` maps reference names
// ("cam.flux", "i0") to values; objectives referring to other objectives see their raw values.
// An objective whose own name is in `outputs` takes that value directly (ask-tell drivers do this).
// Then validity.min_flux (against every "<camera>.flux" given) and each objective's constraint.
// Throws InvalidInput naming the first output that is missing.
Assessment assess(const Beamline& b, const std::map<std::string, double>& outputs);

}  // namespace alignd::config
