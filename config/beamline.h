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
    std::optional<double> speed;      // units/s for a setpoint/readback DOF (motor: VELO)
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

struct Objective {
    std::string name;
    Expression from;  // what it is computed from (a camera output, a scalar detector, arithmetic)
    Transform transform = Transform::none;
    Target target;
    double weight = 1;
    std::optional<Interval> constraint;  // outside these bounds, the point counts as invalid
    Location where;
};

// The beam statistics a camera detector provides: the names after "camera." in `from:`.
const std::vector<std::string>& camera_outputs();
// The image-quality labels `validity.reject` may name.
const std::vector<std::string>& quality_labels();

struct Validity {
    std::optional<double> min_flux;   // below this flux (counts), a measurement is invalid
    std::vector<std::string> reject;  // image-quality labels that make a measurement invalid
};

struct Control {
    std::vector<std::string> write_hosts;  // hosts allowed to write the daemon's control PVs
    std::string trigger;                   // an external trigger PV, used instead of ${prefix}Start
};

enum class InitMethod { sobol, lhs, random, points };
enum class AfterConvergence { best, start, stay };

struct Plateau {
    int batches = 5;  // the best fitness has not improved by `tolerance` for this many batches
    double tolerance = 0.01;
};

struct LowAcquisition {
    double threshold = 0;  // acquisition values (log scale for log acquisitions) below this ...
    int batches = 3;       // ... for this many consecutive batches
};

struct Stop {
    int max_evaluations = 100;
    std::optional<Plateau> plateau;
    std::optional<LowAcquisition> low_acquisition;
    std::optional<double> wall_clock;  // seconds
};

struct AgentSettings {
    InitMethod init = InitMethod::sobol;
    int init_points = 0;                                 // 0: twice the number of active DOFs
    std::vector<std::map<std::string, double>> init_at;  // for InitMethod::points
    std::string acquisition = "qlogei";
    double beta = 2.0;  // UCB exploration weight
    int batch = 1;
    int refit_every = 1;  // refit hyperparameters every this many batches (models update every batch)
    Stop stop;
    std::uint64_t seed = 0;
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

// The value of every objective for one measurement: `outputs` maps reference names
// ("cam.flux", "i0") to values; objectives referring to other objectives see their raw values.
// An objective whose own name is in `outputs` takes that value directly (ask-tell drivers do this).
// Throws InvalidInput naming the first output that is missing.
std::map<std::string, double> objective_values(const Beamline& b,
                                               const std::map<std::string, double>& outputs);

}  // namespace alignd::config
