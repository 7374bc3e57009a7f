#include "core/agent/agent.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "core/acquisition/cost_aware.h"
#include "core/acquisition/expected_improvement.h"
#include "core/acquisition/expected_mean.h"
#include "core/acquisition/log_expected_improvement.h"
#include "core/acquisition/outcome_constraint.h"
#include "core/acquisition/pending.h"
#include "core/acquisition/probability_of_improvement.h"
#include "core/acquisition/q_expected_improvement.h"
#include "core/acquisition/q_expected_mean.h"
#include "core/acquisition/q_log_expected_improvement.h"
#include "core/acquisition/q_probability_of_improvement.h"
#include "core/acquisition/q_upper_confidence_bound.h"
#include "core/acquisition/upper_confidence_bound.h"
#include "core/acquisition/validity_quadrature.h"
#include "core/classifier/dirichlet_classifier.h"
#include "core/composite/affine_fitness.h"
#include "core/composite/composite_sampler.h"
#include "core/error.h"
#include "core/gp/gp.h"
#include "core/gp/normalize.h"
#include "core/optimize/optimize_acquisition.h"
#include "core/routing/route.h"
#include "core/sampling/normal_base_samples.h"
#include "core/sampling/sobol.h"
#include "core/stop/exhausted_acquisition.h"
#include "core/stop/max_evaluations.h"
#include "core/stop/plateau.h"
#include "core/stop/wall_clock.h"

namespace alignd {

const char* to_string(StopReason r) {
    switch (r) {
        case StopReason::none:
            return "none";
        case StopReason::max_evaluations:
            return "max_evaluations";
        case StopReason::wall_clock:
            return "wall_clock";
        case StopReason::plateau:
            return "plateau";
        case StopReason::exhausted_acquisition:
            return "exhausted_acquisition";
    }
    return "unknown";
}

Observation make_observation(const Problem& problem, const NamedPoint& readbacks,
                             std::map<std::string, double> outputs, bool valid, std::string reason) {
    Observation o;
    o.x.assign(problem.dofs.size(), std::numeric_limits<double>::quiet_NaN());
    for (const auto& [name, value] : readbacks)
        o.x[static_cast<std::size_t>(problem.dof_index(name))] = value;
    for (std::size_t i = 0; i < o.x.size(); ++i)
        if (std::isnan(o.x[i]))
            throw InvalidInput("observation lacks a readback of DOF '" + problem.dofs[i].name + "'");
    o.outputs = std::move(outputs);
    o.valid = valid;
    o.reason = std::move(reason);
    return o;
}

namespace {
using acquisition::Acquisition;
using acquisition::AcquisitionContext;
using ModelPtr = std::shared_ptr<const Model>;
using GPPtr = std::shared_ptr<gp::GaussianProcess>;

Eigen::VectorXd active_bound(const Problem& p, const std::vector<int>& active, bool upper) {
    Eigen::VectorXd b(static_cast<Eigen::Index>(active.size()));
    for (std::size_t j = 0; j < active.size(); ++j)
        b(static_cast<Eigen::Index>(j)) = upper ? p.dofs[active[j]].upper : p.dofs[active[j]].lower;
    return b;
}

double default_clock() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\')
            out += '\\', out += c;
        else if (c == '\n')
            out += "\\n";
        else if (static_cast<unsigned char>(c) < 0x20)
            out += ' ';
        else
            out += c;
    }
    return out + "\"";
}

std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream os;
    os << std::setprecision(17) << v;
    return os.str();
}
}  // namespace

struct Agent::Impl {
    Problem problem;
    AgentOptions opt;
    std::vector<double> current;
    std::function<double()> clock;
    double t0 = 0.0;

    std::vector<int> active;
    int da = 0;
    gp::InputNormalizer norm;
    std::vector<int> fit_objs, con_objs;  // objective indices
    std::vector<double> coeff;            // fitness = sum coeff_k transform(output_k) (affine case)

    std::vector<std::vector<double>> fixed_design;  // current + operator points
    sampling::SobolSequence sobol;
    Eigen::MatrixXd sobol_points;  // normalized active coordinates, grown on demand
    int design_size = 0;
    int cursor = 0;         // design points handed out
    int batch_counter = 0;  // next batch index

    std::vector<HistoryEntry> history;

    // Models over the active DOFs (normalized): one per fitness objective (composite) or one for
    // the fitness (single output); one per constraint; the validity classifier.
    std::vector<GPPtr> fitness_gps;
    std::vector<GPPtr> constraint_gps;
    // With kernel_selection: each latent GP's S = 0 restriction (ARD), fitted beside it; the slot
    // in fitness_gps / constraint_gps holds whichever predicts better.
    struct KernelPair {
        GPPtr latent, ard;
    };
    std::vector<KernelPair> fitness_pairs, constraint_pairs;
    std::unique_ptr<classifier::DirichletClassifier> classifier;
    bool models_ready = false;
    int tells = 0;
    int asks = 0;

    stop::RunState run;
    double tr_length = 0.4;
    AskReport report;
    RefitReport refit_report;
    std::vector<ModelHyperparameters> refit_pending;  // filled by report_fit() during one tell

    Impl(Problem p, AgentOptions o, std::vector<double> x0)
        : problem(std::move(p)),
          opt(std::move(o)),
          current(std::move(x0)),
          active(problem.active_indices()),
          da(static_cast<int>(active.size())),
          norm(active_bound(problem, active, false), active_bound(problem, active, true)),
          sobol(std::max(1, static_cast<int>(problem.active_indices().size())), true, opt.seed) {}

    bool custom_fitness() const { return problem.fitness.has_value() && opt.composite; }

    // --- fitness and data -------------------------------------------------------------------
    double fitness_of(const std::map<std::string, double>& outputs) const {
        Eigen::VectorXd g(static_cast<Eigen::Index>(fit_objs.size()));
        for (std::size_t k = 0; k < fit_objs.size(); ++k) {
            const Objective& o = problem.objectives[fit_objs[k]];
            const auto it = outputs.find(o.name);
            if (it == outputs.end()) return std::numeric_limits<double>::quiet_NaN();
            g(static_cast<Eigen::Index>(k)) = apply_transform(o.transform, it->second);
        }
        if (!g.allFinite()) return std::numeric_limits<double>::quiet_NaN();
        if (problem.fitness) return problem.fitness->value(g);
        double f = 0.0;
        for (std::size_t k = 0; k < coeff.size(); ++k) f += coeff[k] * g(static_cast<Eigen::Index>(k));
        return f;
    }

    Eigen::RowVectorXd to_unit(const std::vector<double>& x) const {
        Eigen::VectorXd a(da);
        for (int j = 0; j < da; ++j) a(j) = x[active[j]];
        return norm.to_unit(a).transpose();
    }

    std::vector<double> from_unit(const Eigen::RowVectorXd& u) const {
        std::vector<double> x = current;
        const Eigen::VectorXd raw = norm.from_unit(Eigen::VectorXd(u.transpose()));
        for (int j = 0; j < da; ++j) {
            const Dof& d = problem.dofs[active[j]];
            x[active[j]] = std::clamp(raw(j), d.lower, d.upper);
        }
        return x;
    }

    // A valid reading with a fitness whose outcome constraints all hold: a candidate for the best point.
    bool feasible(const HistoryEntry& h) const {
        if (!h.valid || !std::isfinite(h.fitness)) return false;
        for (int k : con_objs) {
            const Objective& o = problem.objectives[k];
            const auto it = h.outputs.find(o.name);
            if (it == h.outputs.end()) return false;
            const double g = apply_transform(o.transform, it->second);
            if (!(g >= o.lower && g <= o.upper)) return false;
        }
        return true;
    }

    int num_observations_told() const { return static_cast<int>(history.size()); }

    int num_valid_fitness() const {
        int n = 0;
        for (const auto& h : history) n += (h.valid && std::isfinite(h.fitness)) ? 1 : 0;
        return n;
    }

    // --- models -----------------------------------------------------------------------------
    gp::GPOptions gp_options() const {
        gp::GPOptions g;
        switch (opt.kernel) {
            case KernelTransform::latent:
                g.kernel.transform = kernel::TransformKind::latent;
                break;
            case KernelTransform::ard:
                g.kernel.transform = kernel::TransformKind::ard;
                break;
            case KernelTransform::isotropic:
                g.kernel.transform = kernel::TransformKind::isotropic;
                break;
        }
        if (opt.kernel == KernelTransform::latent) {
            // DOFs sharing a group name are coupled; no names at all means every DOF is coupled.
            std::map<std::string, std::vector<int>> groups;
            bool any = false;
            for (int j = 0; j < da; ++j) {
                const std::string& name = problem.dofs[active[j]].group;
                if (name.empty()) continue;
                any = true;
                groups[name].push_back(j);
            }
            kernel::LatentGroups lg;
            for (auto& [name, members] : groups)
                if (members.size() >= 2) lg.push_back(members);
            if (any && lg.empty()) g.kernel.transform = kernel::TransformKind::ard;
            g.kernel.latent_groups = lg;
            // Skew entries S_ij ~ N(0, s^2): one axis of a group of g coupled DOFs rotates through
            // g - 1 entries, so s = 1 / sqrt(g - 1) keeps the prior rotation of an axis the same for
            // every group size (s = 1 for coupled pairs; a fully coupled 6-D space gets 0.45
            // instead of letting 15 free rotations fit a dozen points).
            std::size_t largest = any ? 0 : static_cast<std::size_t>(da);
            for (const auto& members : lg) largest = std::max(largest, members.size());
            if (largest > 2) g.priors.skew_scale = 1.0 / std::sqrt(static_cast<double>(largest - 1));
        }
        return g;
    }

    // Fits the latent GP and its S = 0 restriction and keeps the one with the higher leave-one-out
    // log predictive probability (Rasmussen and Williams Eq. 5.10-5.12), less 1 nat per skew entry
    // for the latent one. A MAP fit can use the d(d-1)/2 rotations to raise the marginal likelihood
    // of a dozen points, so the likelihood cannot judge them; the held-out predictions can. A tie
    // keeps the simpler ARD kernel. Only the model in use is reported.
    void train_selected(KernelPair& pair, GPPtr& chosen, const std::vector<Eigen::RowVectorXd>& xs,
                        const std::vector<double>& ys, bool refit) {
        const gp::GPOptions lat = gp_options();
        if (!opt.kernel_selection || lat.kernel.transform != kernel::TransformKind::latent) {
            if (const auto fr = train(chosen, xs, ys, refit, lat)) report_fit(*chosen, *fr);
            return;
        }
        if (xs.empty()) return;
        gp::GPOptions ard = lat;
        ard.kernel.transform = kernel::TransformKind::ard;
        ard.kernel.latent_groups.clear();
        const auto fit_latent = train(pair.latent, xs, ys, refit, lat);
        const auto fit_ard = train(pair.ard, xs, ys, refit, ard);
        // Akaike's penalty, 1 nat per skew entry: the held-out points were part of the data the
        // skew entries were fitted to, so leave-one-out flatters the kernel with more of them.
        const int skew_entries = pair.latent->kernel().transform().num_skew();
        const bool latent_wins = pair.latent->leave_one_out_log_predictive() - skew_entries >
                                 pair.ard->leave_one_out_log_predictive();
        chosen = latent_wins ? pair.latent : pair.ard;
        if (const auto& fr = latent_wins ? fit_latent : fit_ard) report_fit(*chosen, *fr);
    }

    // Sets the model's data (creating it with `options` when absent) and refits its hyperparameters
    // when it is new or `refit`; returns the fit's report when it fitted.
    std::optional<gp::FitReport> train(GPPtr& model, const std::vector<Eigen::RowVectorXd>& xs,
                                       const std::vector<double>& ys, bool refit,
                                       const gp::GPOptions& options) {
        if (xs.empty()) return std::nullopt;
        Eigen::MatrixXd X(static_cast<Eigen::Index>(xs.size()), da);
        Eigen::VectorXd y(static_cast<Eigen::Index>(ys.size()));
        for (std::size_t i = 0; i < xs.size(); ++i) {
            X.row(static_cast<Eigen::Index>(i)) = xs[i];
            y(static_cast<Eigen::Index>(i)) = ys[i];
        }
        const bool fresh = !model;
        if (fresh) model = std::make_shared<gp::GaussianProcess>(da, options);
        model->set_data(X, y);
        if (!fresh && !refit) return std::nullopt;
        gp::FitOptions fo;
        fo.random_restarts = opt.fit_restarts;
        fo.seed = opt.seed * 7919u + static_cast<std::uint64_t>(tells);
        return model->fit(fo);
    }

    void report_fit(const gp::GaussianProcess& g, const gp::FitReport& fr) {
        refit_pending.push_back(describe(g, "", fr.objective, fr.log_marginal_likelihood));
    }

    static ModelHyperparameters describe(const gp::GaussianProcess& g, std::string name, double objective,
                                         double lml) {
        ModelHyperparameters m;
        m.model = std::move(name);
        m.names = g.hyperparameter_names();
        const Eigen::VectorXd theta = g.hyperparameters();
        m.values.assign(theta.data(), theta.data() + theta.size());
        m.objective = objective;
        m.log_marginal_likelihood = lml;
        m.observations = g.num_observations();
        return m;
    }

    // Names the GPs train() just refit and, when any was, publishes them as the latest refit.
    void name_pending(std::size_t from, const std::string& name) {
        for (std::size_t i = from; i < refit_pending.size(); ++i) refit_pending[i].model = name;
    }

    void update_models() {
        const bool refit = opt.refit_every <= 1 || (tells % opt.refit_every) == 0;
        refit_pending.clear();
        // Every output's GP sees the valid observations where that output is finite.
        auto collect = [&](auto value_of) {
            std::pair<std::vector<Eigen::RowVectorXd>, std::vector<double>> d;
            for (const auto& h : history) {
                if (!h.valid) continue;
                const double v = value_of(h);
                if (!std::isfinite(v)) continue;
                d.first.push_back(to_unit(h.x));
                d.second.push_back(v);
            }
            return d;
        };
        auto output = [&](int obj) {
            return [this, obj](const HistoryEntry& h) {
                const Objective& o = problem.objectives[obj];
                const auto it = h.outputs.find(o.name);
                if (!std::isfinite(h.fitness) || it == h.outputs.end())
                    return std::numeric_limits<double>::quiet_NaN();
                return apply_transform(o.transform, it->second);
            };
        };
        if (opt.composite) {
            fitness_gps.resize(fit_objs.size());
            fitness_pairs.resize(fit_objs.size());
            for (std::size_t k = 0; k < fit_objs.size(); ++k) {
                auto [xs, ys] = collect(output(fit_objs[k]));
                const std::size_t from = refit_pending.size();
                train_selected(fitness_pairs[k], fitness_gps[k], xs, ys, refit);
                name_pending(from, problem.objectives[fit_objs[k]].name);
            }
        } else {
            fitness_gps.resize(1);
            fitness_pairs.resize(1);
            auto [xs, ys] = collect([](const HistoryEntry& h) { return h.fitness; });
            train_selected(fitness_pairs[0], fitness_gps[0], xs, ys, refit);
            name_pending(0, "fitness");
        }
        constraint_gps.resize(con_objs.size());
        constraint_pairs.resize(con_objs.size());
        for (std::size_t k = 0; k < con_objs.size(); ++k) {
            auto [xs, ys] = collect(output(con_objs[k]));
            const std::size_t from = refit_pending.size();
            train_selected(constraint_pairs[k], constraint_gps[k], xs, ys, refit);
            name_pending(from, problem.objectives[con_objs[k]].name);
        }
        models_ready =
            std::all_of(fitness_gps.begin(), fitness_gps.end(), [](const GPPtr& g) { return bool(g); });
        // The classifier only matters once something was invalid.
        if (problem.model_validity) {
            int invalid = 0;
            for (const auto& h : history) invalid += h.valid ? 0 : 1;
            if (invalid > 0 && invalid < static_cast<int>(history.size())) {
                Eigen::MatrixXd X(static_cast<Eigen::Index>(history.size()), da);
                std::vector<int> labels;
                for (std::size_t i = 0; i < history.size(); ++i) {
                    X.row(static_cast<Eigen::Index>(i)) = to_unit(history[i].x);
                    labels.push_back(history[i].valid ? 1 : 0);
                }
                if (!classifier) {
                    classifier::DirichletClassifierOptions co;
                    co.seed = opt.seed;
                    co.gp = gp_options();
                    co.gp.kernel.transform = kernel::TransformKind::ard;
                    co.fit.random_restarts = opt.fit_restarts;
                    classifier = std::make_unique<classifier::DirichletClassifier>(da, co);
                }
                classifier->train(X, labels);
                // The classifier refits its class GPs at every train(); report them with the rest.
                for (int c = 0; c < classifier->num_classes(); ++c) {
                    const gp::GaussianProcess& g = classifier->class_model(c);
                    refit_pending.push_back(describe(g, "validity/class" + std::to_string(c), g.objective(),
                                                     g.log_marginal_likelihood()));
                }
            }
        }
        if (!refit_pending.empty()) {
            ++refit_report.count;
            refit_report.tell = tells;
            refit_report.observations = static_cast<int>(history.size());
            refit_report.batch = history.empty() ? -1 : history.back().batch;
            refit_report.models = std::move(refit_pending);
            refit_pending.clear();
        }
    }

    std::vector<ModelPtr> fitness_models() const { return {fitness_gps.begin(), fitness_gps.end()}; }

    // The fitness as one Gaussian model, when it is one (affine composite, or single output).
    ModelPtr gaussian_fitness(const std::vector<ModelPtr>& outs) const {
        if (!opt.composite) return outs.front();
        if (problem.fitness) return nullptr;
        return std::make_shared<composite::AffineFitnessModel>(outs, coeff);
    }

    std::shared_ptr<const acquisition::FitnessSampler> sampler(const std::vector<ModelPtr>& outs, int q,
                                                               std::uint64_t seed) const {
        const int S = std::max(1, opt.mc_samples);
        if (ModelPtr fm = gaussian_fitness(outs))
            return std::make_shared<acquisition::GaussianSampler>(fm,
                                                                  sampling::normal_base_samples(S, q, seed));
        std::vector<Eigen::MatrixXd> base;
        for (std::size_t k = 0; k < outs.size(); ++k)
            base.push_back(sampling::normal_base_samples(S, q, seed + 104729u * (k + 1)));
        return std::make_shared<composite::CompositeSampler>(outs, base, problem.fitness->value,
                                                             problem.fitness->gradient);
    }

    AcquisitionContext context(const std::vector<ModelPtr>& outs) const {
        AcquisitionContext c;
        c.beta = opt.ucb_beta;
        std::vector<Eigen::RowVectorXd> xs, feasible_xs;
        std::vector<double> fs;
        for (const auto& h : history)
            if (h.valid && std::isfinite(h.fitness)) {
                xs.push_back(to_unit(h.x));
                fs.push_back(h.fitness);
                if (feasible(h)) feasible_xs.push_back(xs.back());
            }
        const Eigen::Map<const Eigen::VectorXd> f(fs.data(), static_cast<Eigen::Index>(fs.size()));
        c.baseline = f.minCoeff();
        const double mean = f.mean();
        c.scale = fs.size() > 1 ? std::sqrt((f.array() - mean).square().mean()) : 1.0;
        if (!(c.scale > 1e-12)) c.scale = 1.0;
        // Incumbent: the best posterior mean at observed points (robust to noise), or the best
        // observation when the fitness is not Gaussian.
        c.best_f = f.maxCoeff();
        if (ModelPtr fm = gaussian_fitness(outs)) {
            // Over the feasible points when there are any: an infeasible incumbent would make every
            // feasible improvement look worthless.
            const auto& inc = feasible_xs.empty() ? xs : feasible_xs;
            Eigen::MatrixXd X(static_cast<Eigen::Index>(inc.size()), da);
            for (std::size_t i = 0; i < inc.size(); ++i) X.row(static_cast<Eigen::Index>(i)) = inc[i];
            c.best_f = fm->marginal_posterior(X).mean.maxCoeff();
        }
        std::vector<std::shared_ptr<const ValidityModel>> w;
        if (classifier) {
            // The same expectation the classifier averages over 256 samples, by Gauss-Hermite
            // quadrature (validity_quadrature.h): it is evaluated at every L-BFGS step. The
            // classifier outlives every acquisition built during one ask.
            w.push_back(std::make_shared<acquisition::ValidityQuadrature>(*classifier, 1));
        }
        for (std::size_t k = 0; k < con_objs.size(); ++k) {
            if (!constraint_gps[k]) continue;
            const Objective& o = problem.objectives[con_objs[k]];
            w.push_back(
                std::make_shared<acquisition::OutcomeConstraint>(constraint_gps[k], o.lower, o.upper));
        }
        c.weights = acquisition::PointWeights(std::move(w));
        return c;
    }

    routing::MotionModel motion_model() const {
        routing::MotionModel m = routing::MotionModel::uniform(problem.num_dofs(), 1.0);
        for (int i = 0; i < problem.num_dofs(); ++i) {
            m.speed(i) = problem.dofs[i].speed;
            m.acceleration(i) = problem.dofs[i].acceleration;
            m.settle(i) = problem.dofs[i].settle;
        }
        return m;
    }

    std::unique_ptr<Acquisition> make_acquisition(const std::vector<ModelPtr>& outs,
                                                  const AcquisitionContext& c, int q, bool monte_carlo,
                                                  std::uint64_t seed) const {
        ModelPtr fm = gaussian_fitness(outs);
        if (!monte_carlo && fm) {
            std::unique_ptr<Acquisition> a;
            switch (opt.acquisition) {
                case AcquisitionKind::expected_improvement:
                    a = std::make_unique<acquisition::ExpectedImprovement>(fm, c);
                    break;
                case AcquisitionKind::log_expected_improvement:
                    a = std::make_unique<acquisition::LogExpectedImprovement>(fm, c);
                    break;
                case AcquisitionKind::probability_of_improvement:
                    a = std::make_unique<acquisition::ProbabilityOfImprovement>(fm, c);
                    break;
                case AcquisitionKind::upper_confidence_bound:
                    a = std::make_unique<acquisition::UpperConfidenceBound>(fm, c);
                    break;
                case AcquisitionKind::expected_mean:
                    a = std::make_unique<acquisition::ExpectedMean>(fm, c);
                    break;
            }
            const bool ei_like = opt.acquisition == AcquisitionKind::expected_improvement ||
                                 opt.acquisition == AcquisitionKind::log_expected_improvement;
            if (opt.cost_aware && ei_like) {
                // Motion restricted to the active DOFs; the inactive ones do not move.
                routing::MotionModel full = motion_model(), m = routing::MotionModel::uniform(da, 1.0);
                for (int j = 0; j < da; ++j) {
                    m.speed(j) = full.speed(active[j]);
                    m.acceleration(j) = full.acceleration(active[j]);
                    m.settle(j) = full.settle(active[j]);
                }
                return std::make_unique<acquisition::CostAwareAcquisition>(
                    std::shared_ptr<const Acquisition>(std::move(a)), m, to_unit(current).transpose(),
                    norm.scale());
            }
            return a;
        }
        auto s = sampler(outs, q, seed);
        switch (opt.acquisition) {
            case AcquisitionKind::expected_improvement:
                return std::make_unique<acquisition::QExpectedImprovement>(s, c);
            case AcquisitionKind::log_expected_improvement:
                return std::make_unique<acquisition::QLogExpectedImprovement>(s, c);
            case AcquisitionKind::probability_of_improvement:
                return std::make_unique<acquisition::QProbabilityOfImprovement>(s, c);
            case AcquisitionKind::upper_confidence_bound:
                return std::make_unique<acquisition::QUpperConfidenceBound>(s, c);
            case AcquisitionKind::expected_mean:
                return std::make_unique<acquisition::QExpectedMean>(s, c);
        }
        throw InvalidInput("unknown acquisition kind");
    }

    int best_valid_index(bool by_model) const {
        int best = -1;
        double best_v = -std::numeric_limits<double>::infinity();
        std::vector<int> idx;
        for (std::size_t i = 0; i < history.size(); ++i)
            if (feasible(history[i])) idx.push_back(static_cast<int>(i));
        if (idx.empty()) return -1;
        Eigen::VectorXd v(static_cast<Eigen::Index>(idx.size()));
        ModelPtr fm = (by_model && models_ready) ? gaussian_fitness(fitness_models()) : nullptr;
        if (fm) {
            Eigen::MatrixXd X(static_cast<Eigen::Index>(idx.size()), da);
            for (std::size_t i = 0; i < idx.size(); ++i)
                X.row(static_cast<Eigen::Index>(i)) = to_unit(history[idx[i]].x);
            v = fm->marginal_posterior(X).mean;
        } else {
            for (std::size_t i = 0; i < idx.size(); ++i)
                v(static_cast<Eigen::Index>(i)) = history[idx[i]].fitness;
        }
        for (std::size_t i = 0; i < idx.size(); ++i)
            if (v(static_cast<Eigen::Index>(i)) > best_v) {
                best_v = v(static_cast<Eigen::Index>(i));
                best = idx[i];
            }
        return best;
    }

    // The history entry `index` as a BestPoint, with the fitness's posterior mean there when the
    // models give a Gaussian fitness (otherwise the observed fitness).
    BestPoint best_point(int index) const {
        BestPoint b;
        b.index = index;
        if (index < 0) return b;
        const HistoryEntry& h = history[static_cast<std::size_t>(index)];
        b.x = h.x;
        b.fitness = h.fitness;
        b.posterior_mean = h.fitness;
        if (models_ready)
            if (ModelPtr fm = gaussian_fitness(fitness_models()))
                b.posterior_mean = fm->marginal_posterior(to_unit(h.x)).mean(0);
        return b;
    }

    double best_observed_fitness() const {
        double b = -std::numeric_limits<double>::infinity();
        for (const auto& h : history)
            if (feasible(h)) b = std::max(b, h.fitness);
        return b;
    }

    // --- initial design -----------------------------------------------------------------------
    std::vector<double> design_point(int i) {
        if (i < static_cast<int>(fixed_design.size())) return fixed_design[static_cast<std::size_t>(i)];
        const int s = i - static_cast<int>(fixed_design.size());
        while (sobol_points.rows() <= s) {
            const Eigen::MatrixXd more = sobol.draw(16);
            const Eigen::Index r = sobol_points.rows();
            sobol_points.conservativeResize(r + more.rows(), da);
            sobol_points.bottomRows(more.rows()) = more;
        }
        return from_unit(sobol_points.row(s));
    }

    // --- the BO step ----------------------------------------------------------------------------
    Eigen::MatrixXd propose(int q) {
        const std::vector<ModelPtr> outs = fitness_models();
        const AcquisitionContext ctx = context(outs);
        const std::uint64_t seed = opt.seed * 1000003u + static_cast<std::uint64_t>(asks);
        optimize::Box box = optimize::Box::unit(da);
        const Eigen::RowVectorXd here = to_unit(current);
        if (!opt.max_step.empty()) {
            optimize::Box step{Eigen::VectorXd(da), Eigen::VectorXd(da)};
            for (int j = 0; j < da; ++j) {
                const Dof& d = problem.dofs[active[j]];
                const double half = opt.max_step[active[j]] / (d.upper - d.lower);
                step.lower(j) = here(j) - half;
                step.upper(j) = here(j) + half;
            }
            box = box.intersect(step);
        }
        const int best = best_valid_index(true);
        if (opt.trust_region && best >= 0) {
            const Eigen::RowVectorXd centre = to_unit(history[best].x);
            optimize::Box tr{(centre.array() - tr_length / 2).matrix().transpose(),
                             (centre.array() + tr_length / 2).matrix().transpose()};
            // What the motors can reach (max_step) comes first: when the trust region lies beyond
            // it, search the reachable box alone rather than nothing.
            const bool overlap = (tr.lower.array() <= box.upper.array()).all() &&
                                 (box.lower.array() <= tr.upper.array()).all();
            if (overlap) box = box.intersect(tr);
        }
        optimize::OptimizeOptions oo;
        oo.raw_candidates = opt.raw_candidates;
        oo.restarts = opt.restarts;
        oo.seed = seed;
        if (best >= 0) {
            // Candidates around the incumbent so local refinement competes with exploration.
            std::mt19937_64 rng(seed);
            std::normal_distribution<double> n01;
            const Eigen::RowVectorXd centre = to_unit(history[best].x);
            for (double spread : {0.005, 0.02, 0.05, 0.1}) {
                Eigen::MatrixXd b(q, da);
                for (int i = 0; i < q; ++i)
                    for (int j = 0; j < da; ++j) b(i, j) = centre(j) + spread * n01(rng);
                oo.extra_candidates.push_back(b);
            }
        }
        optimize::OptimizeResult r;
        if (q == 1) {
            auto acq = make_acquisition(outs, ctx, 1, !gaussian_fitness(outs), seed);
            r = optimize::optimize_joint(*acq, 1, box, oo);
        } else if (opt.batch_strategy == BatchStrategy::joint) {
            auto acq = make_acquisition(outs, ctx, q, true, seed);
            r = optimize::optimize_joint(*acq, q, box, oo);
        } else if (opt.batch_strategy == BatchStrategy::sequential_greedy) {
            std::shared_ptr<const Acquisition> joint = make_acquisition(outs, ctx, q, true, seed);
            optimize::AcquisitionFactory factory =
                [&](const Eigen::MatrixXd& chosen) -> std::unique_ptr<Acquisition> {
                return std::make_unique<acquisition::PendingPointsAcquisition>(joint, chosen);
            };
            r = optimize::optimize_sequential(factory, q, box, oo);
        } else {
            optimize::AcquisitionFactory factory = [&](const Eigen::MatrixXd& chosen) {
                if (chosen.rows() == 0) return make_acquisition(outs, ctx, 1, !gaussian_fitness(outs), seed);
                // Kriging believer: condition every output GP on its own posterior mean at the chosen points.
                std::vector<ModelPtr> fantasy;
                for (const auto& g : fitness_gps)
                    fantasy.push_back(std::make_shared<gp::GaussianProcess>(
                        g->condition_on(chosen, g->marginal_posterior(chosen).mean)));
                return make_acquisition(fantasy, ctx, 1, !gaussian_fitness(fantasy), seed + chosen.rows());
            };
            r = optimize::optimize_sequential(factory, q, box, oo);
        }
        report.acquisition_value = r.value;
        // Exhaustion diagnostic: the plain EI of the fitness at the proposed points.
        AcquisitionContext plain = ctx;
        plain.weights = acquisition::PointWeights();
        double max_ei = 0.0;
        if (ModelPtr fm = gaussian_fitness(outs)) {
            max_ei = acquisition::ExpectedImprovement(fm, plain).values(r.X, 1).maxCoeff();
        } else {
            acquisition::QExpectedImprovement qei(sampler(outs, 1, seed + 17), plain);
            max_ei = qei.values(r.X, 1).maxCoeff();
        }
        double noise = 0.0;
        if (ModelPtr fm = gaussian_fitness(outs))
            noise = fm->noise_variance();
        else
            for (std::size_t k = 0; k < outs.size(); ++k) noise += outs[k]->noise_variance();
        report.max_expected_improvement = max_ei;
        run.ei_over_noise.push_back(max_ei / std::sqrt(std::max(noise, 1e-300)));
        return r.X;
    }
};

Agent::Agent(Problem problem, AgentOptions options, std::vector<double> current_position) {
    problem.validate();
    if (static_cast<int>(current_position.size()) != problem.num_dofs())
        throw InvalidInput("starting position has " + std::to_string(current_position.size()) +
                           " values for " + std::to_string(problem.num_dofs()) + " DOFs");
    for (std::size_t i = 0; i < current_position.size(); ++i)
        if (!std::isfinite(current_position[i]))
            throw InvalidInput("starting position of DOF '" + problem.dofs[i].name + "' is not finite");
    if (!options.max_step.empty() && static_cast<int>(options.max_step.size()) != problem.num_dofs())
        throw InvalidInput("max_step needs one value per DOF");
    if (options.batch_strategy == BatchStrategy::kriging_believer && options.composite && problem.fitness)
        throw InvalidInput(
            "Kriging-believer batches need a Gaussian fitness (affine composite or single output)");
    impl_ = std::make_unique<Impl>(std::move(problem), std::move(options), std::move(current_position));
    Impl& s = *impl_;
    s.clock = s.opt.clock ? s.opt.clock : std::function<double()>(default_clock);
    s.t0 = s.clock();
    s.tr_length = s.opt.trust_region_initial;
    for (int k = 0; k < static_cast<int>(s.problem.objectives.size()); ++k) {
        const Objective& o = s.problem.objectives[k];
        if (o.is_constraint()) {
            s.con_objs.push_back(k);
        } else {
            s.fit_objs.push_back(k);
            s.coeff.push_back(o.weight * (o.target == Target::maximize ? 1.0 : -1.0));
        }
    }
    if (s.opt.current_position_first) s.fixed_design.push_back(s.current);
    for (const auto& p : s.opt.operator_points) {
        if (static_cast<int>(p.size()) != s.problem.num_dofs())
            throw InvalidInput("an operator point has " + std::to_string(p.size()) + " values for " +
                               std::to_string(s.problem.num_dofs()) + " DOFs");
        s.fixed_design.push_back(p);
    }
    const int n0 = s.opt.initial_points > 0 ? s.opt.initial_points : 2 * s.da;
    s.design_size = std::max(n0, static_cast<int>(s.fixed_design.size()));
}

Agent::~Agent() = default;
Agent::Agent(Agent&&) noexcept = default;
Agent& Agent::operator=(Agent&&) noexcept = default;

const Problem& Agent::problem() const {
    return impl_->problem;
}
const AgentOptions& Agent::options() const {
    return impl_->opt;
}
const RefitReport& Agent::last_refit() const {
    return impl_->refit_report;
}

const AskReport& Agent::last_ask() const {
    return impl_->report;
}

std::vector<std::vector<double>> Agent::ask(int q) {
    Impl& s = *impl_;
    if (q < 1) throw InvalidInput("ask() needs q >= 1, got " + std::to_string(q));
    const double t_start = s.clock();
    s.report = AskReport{};
    std::vector<std::vector<double>> points;
    s.cursor = std::max(s.cursor, s.num_observations_told());
    const bool design_phase = s.cursor < s.design_size || s.num_valid_fitness() < 2 || !s.models_ready;
    if (design_phase) {
        s.report.initial_design = true;
        for (int i = 0; i < q; ++i) points.push_back(s.design_point(s.cursor++));
    } else {
        try {
            const Eigen::MatrixXd X = s.propose(q);
            for (Eigen::Index i = 0; i < X.rows(); ++i) points.push_back(s.from_unit(X.row(i)));
        } catch (const Error& e) {
            s.report.fallback = true;
            s.report.note = e.what();
            points.clear();
            for (int i = 0; i < q; ++i) points.push_back(s.design_point(s.cursor++));
        }
        ++s.asks;
    }
    // Order the batch for least travel time from where the motors are.
    const routing::MotionModel motion = s.motion_model();
    Eigen::MatrixXd P(static_cast<Eigen::Index>(points.size()), s.problem.num_dofs());
    for (std::size_t i = 0; i < points.size(); ++i)
        P.row(static_cast<Eigen::Index>(i)) =
            Eigen::Map<const Eigen::RowVectorXd>(points[i].data(), s.problem.num_dofs());
    const Eigen::VectorXd here = Eigen::Map<const Eigen::VectorXd>(s.current.data(), s.problem.num_dofs());
    std::vector<int> given(points.size());
    for (std::size_t i = 0; i < given.size(); ++i) given[i] = static_cast<int>(i);
    s.report.route_seconds_given = routing::path_time(motion, here, P, given);
    s.report.route_seconds_routed = s.report.route_seconds_given;
    if (s.opt.route && points.size() > 1) {
        const std::vector<int> order = routing::route(P, here, motion);
        std::vector<std::vector<double>> routed;
        for (int i : order) routed.push_back(points[static_cast<std::size_t>(i)]);
        points = std::move(routed);
        s.report.route_seconds_routed = routing::path_time(motion, here, P, order);
    }
    s.report.seconds = s.clock() - t_start;
    return points;
}

std::vector<NamedPoint> Agent::ask_named(int q) {
    std::vector<NamedPoint> out;
    for (const auto& p : ask(q)) {
        NamedPoint n;
        for (int i = 0; i < impl_->problem.num_dofs(); ++i)
            n[impl_->problem.dofs[i].name] = p[static_cast<std::size_t>(i)];
        out.push_back(std::move(n));
    }
    return out;
}

void Agent::tell(const std::vector<Observation>& batch) {
    Impl& s = *impl_;
    if (batch.empty()) return;
    // Validate everything before recording anything.
    for (const auto& o : batch) {
        if (static_cast<int>(o.x.size()) != s.problem.num_dofs())
            throw InvalidInput("observation has " + std::to_string(o.x.size()) + " readbacks for " +
                               std::to_string(s.problem.num_dofs()) + " DOFs");
        for (std::size_t i = 0; i < o.x.size(); ++i)
            if (!std::isfinite(o.x[i]))
                throw InvalidInput("readback of DOF '" + s.problem.dofs[i].name + "' is not finite");
        if (!o.valid) continue;
        for (const auto& obj : s.problem.objectives) {
            const auto it = o.outputs.find(obj.name);
            if (it == o.outputs.end())
                throw InvalidInput("valid observation lacks output '" + obj.name + "'");
            if (std::isnan(it->second))
                throw InvalidInput("output '" + obj.name + "' of a valid observation is NaN");
        }
    }
    const int n_before = s.num_observations_told();
    const double best_before = s.best_observed_fitness();
    int max_batch = s.batch_counter - 1;
    for (const auto& o : batch) {
        HistoryEntry h;
        h.index = static_cast<int>(s.history.size());
        h.batch = o.batch >= 0 ? o.batch : s.batch_counter;
        h.time = o.time >= 0.0 ? o.time : s.clock() - s.t0;
        h.x = o.x;
        h.outputs = o.outputs;
        h.valid = o.valid;
        h.reason = o.reason;
        h.fitness = o.valid ? s.fitness_of(o.outputs) : std::numeric_limits<double>::quiet_NaN();
        max_batch = std::max(max_batch, h.batch);
        s.history.push_back(std::move(h));
    }
    s.batch_counter = max_batch + 1;
    s.current = batch.back().x;
    ++s.tells;
    s.update_models();
    const int n_after = s.num_observations_told();
    const double best_after = s.best_observed_fitness();
    if (n_after >= s.design_size && std::isfinite(best_after)) {
        if (n_before < s.design_size || s.run.best_after_batch.empty()) {
            s.run.best_after_batch.push_back(best_after);
        } else {
            s.run.best_after_batch.push_back(best_after);
            // Trust region: grow on success, shrink on failure (TuRBO, Eriksson et al. 2019).
            const bool success = best_after > best_before + 1e-3 * std::abs(best_before);
            s.tr_length = success ? std::min(1.0, s.tr_length * 1.5)
                                  : std::max(s.opt.trust_region_min, s.tr_length * 0.7);
        }
    }
}

void Agent::set_current_position(std::vector<double> x) {
    if (static_cast<int>(x.size()) != impl_->problem.num_dofs())
        throw InvalidInput("current position has " + std::to_string(x.size()) + " values for " +
                           std::to_string(impl_->problem.num_dofs()) + " DOFs");
    impl_->current = std::move(x);
}

const std::vector<double>& Agent::current_position() const {
    return impl_->current;
}

ConvergenceStatus Agent::converged() const {
    const Impl& s = *impl_;
    stop::RunState st = s.run;
    st.evaluations = s.num_observations_told();
    st.elapsed_s = s.clock() - s.t0;
    const StopRules& r = s.opt.stop;
    ConvergenceStatus c;
    auto fire = [&](StopReason why, const std::optional<std::string>& msg) {
        if (c.converged || !msg) return;
        c.converged = true;
        c.reason = why;
        c.message = *msg;
    };
    fire(StopReason::max_evaluations, stop::max_evaluations(st, r.max_evaluations));
    fire(StopReason::wall_clock, stop::wall_clock(st, r.wall_clock_s));
    fire(StopReason::plateau, stop::plateau(st, r.plateau_batches, r.plateau_tolerance));
    fire(StopReason::exhausted_acquisition,
         stop::exhausted_acquisition(st, r.exhausted_batches, r.exhausted_fraction));
    return c;
}

BestPoint Agent::best() const {
    return impl_->best_point(impl_->best_valid_index(true));
}

BestPoint Agent::best_observed() const {
    return impl_->best_point(impl_->best_valid_index(false));
}

int Agent::num_observations() const {
    return impl_->num_observations_told();
}
int Agent::num_batches() const {
    return impl_->batch_counter;
}
const std::vector<HistoryEntry>& Agent::history() const {
    return impl_->history;
}
double Agent::fitness_of(const std::map<std::string, double>& outputs) const {
    return impl_->fitness_of(outputs);
}

namespace {
std::vector<std::string> output_columns(const Problem& p, const std::vector<HistoryEntry>& history) {
    std::vector<std::string> cols;
    std::set<std::string> seen;
    for (const auto& o : p.objectives)
        if (seen.insert(o.name).second) cols.push_back(o.name);
    for (const auto& h : history)
        for (const auto& [name, v] : h.outputs)
            if (seen.insert(name).second) cols.push_back(name);
    return cols;
}
}  // namespace

std::string Agent::history_csv() const {
    const Impl& s = *impl_;
    const auto cols = output_columns(s.problem, s.history);
    std::ostringstream os;
    os << "index,batch,time";
    for (const auto& d : s.problem.dofs) os << ',' << csv_field(d.name);
    for (const auto& c : cols) os << ',' << csv_field(c);
    os << ",valid,reason,fitness\n";
    for (const auto& h : s.history) {
        os << h.index << ',' << h.batch << ',' << number(h.time);
        for (double v : h.x) os << ',' << number(v);
        for (const auto& c : cols) {
            const auto it = h.outputs.find(c);
            os << ',' << (it == h.outputs.end() ? std::string() : number(it->second));
        }
        os << ',' << (h.valid ? 1 : 0) << ',' << csv_field(h.reason) << ','
           << (std::isfinite(h.fitness) ? number(h.fitness) : std::string()) << '\n';
    }
    return os.str();
}

std::string Agent::history_json() const {
    const Impl& s = *impl_;
    std::ostringstream os;
    os << '[';
    for (std::size_t i = 0; i < s.history.size(); ++i) {
        const HistoryEntry& h = s.history[i];
        os << (i ? "," : "") << "{\"index\":" << h.index << ",\"batch\":" << h.batch
           << ",\"time\":" << number(h.time) << ",\"x\":{";
        for (int k = 0; k < s.problem.num_dofs(); ++k)
            os << (k ? "," : "") << json_string(s.problem.dofs[k].name) << ':'
               << number(h.x[static_cast<std::size_t>(k)]);
        os << "},\"outputs\":{";
        bool first = true;
        for (const auto& [name, v] : h.outputs) {
            os << (first ? "" : ",") << json_string(name) << ':' << number(v);
            first = false;
        }
        os << "},\"valid\":" << (h.valid ? "true" : "false") << ",\"reason\":" << json_string(h.reason)
           << ",\"fitness\":" << number(h.fitness) << '}';
    }
    os << ']';
    return os.str();
}

}  // namespace alignd
