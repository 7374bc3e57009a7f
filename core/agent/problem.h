// What is being aligned: the degrees of freedom, the objectives built from measured outputs, and
// whether validity is modelled. A value object, built by config/ from YAML or by hand in tests and
// benchmarks; core/agent sees nothing else of the beamline.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace alignd {

// One motor axis the optimizer may move. Units are the motor's engineering units (EGU).
struct Dof {
    std::string name;
    double lower = 0.0;  // search bounds: where the optimizer may look
    double upper = 1.0;
    bool active = true;  // inactive DOFs are held at their current value (and still recorded)
    std::string group;   // latent coupling group (DOFs sharing a non-empty group share rotations)
    // Motion model for routing and cost-aware acquisition (core/routing/move_time.h).
    double speed = 1.0;         // EGU / s
    double acceleration = 0.0;  // EGU / s^2; 0 means instantaneous acceleration
    double settle = 0.0;        // s after the move, per move (the largest over moving motors counts)
};

enum class Transform { none, log };

// What an objective wants of its (transformed) output.
// - maximize / minimize: a term of the fitness, fitness += weight * (+-1) * transform(output).
// - interval [lower, upper] (either side may be infinite): an outcome constraint; its GP's
//   probability of lying in the interval multiplies the acquisition. Bounds are in transformed units.
enum class Target { maximize, minimize, interval };

struct Objective {
    std::string name;  // the output's name in Observation::outputs
    Transform transform = Transform::none;
    Target target = Target::maximize;
    double weight = 1.0;
    double lower = -std::numeric_limits<double>::infinity();  // interval targets only
    double upper = std::numeric_limits<double>::infinity();

    bool is_constraint() const { return target == Target::interval; }
};

// A fitness other than the default weighted sum: a function of the transformed outputs of the
// fitness objectives (in Problem::objectives order, constraints left out), with its gradient.
// Non-affine fitness makes every acquisition go through Monte-Carlo samples of the outputs.
struct CustomFitness {
    std::function<double(const Eigen::VectorXd&)> value;
    std::function<Eigen::VectorXd(const Eigen::VectorXd&)> gradient;
};

struct Problem {
    std::vector<Dof> dofs;
    std::vector<Objective> objectives;
    // Model validity with the Dirichlet classifier and weight acquisition by p(valid).
    bool model_validity = true;
    std::optional<CustomFitness> fitness;  // empty: affine, sum of weighted transformed outputs

    int num_dofs() const { return static_cast<int>(dofs.size()); }
    int num_active() const;
    // Indices into dofs of the active DOFs, in order.
    std::vector<int> active_indices() const;
    // Index of the DOF or objective of that name; throws InvalidInput naming it when absent.
    int dof_index(const std::string& name) const;
    int objective_index(const std::string& name) const;
    // Checks bounds, names, weights and transforms; throws InvalidInput naming the culprit.
    void validate() const;
};

// Transformed output, e.g. log(flux); returns NaN for a non-positive input to log.
double apply_transform(Transform t, double raw);

}  // namespace alignd
