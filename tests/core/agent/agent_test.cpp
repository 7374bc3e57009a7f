#include <catch2/catch.hpp>
#include <cmath>

#include "core/agent/agent.h"
#include "core/error.h"

using namespace alignd;

namespace {
Dof dof(const char* name, double lower, double upper) {
    Dof d;
    d.name = name;
    d.lower = lower;
    d.upper = upper;
    return d;
}

Problem quadratic_problem() {
    Problem p;
    p.dofs = {dof("x", -1.0, 1.0), dof("y", -1.0, 1.0)};
    Objective f;
    f.name = "f";
    p.objectives = {f};
    return p;
}

double quadratic(const std::vector<double>& x) {
    return -(x[0] - 0.3) * (x[0] - 0.3) - (x[1] + 0.2) * (x[1] + 0.2);
}

Observation observe(const std::vector<double>& x, double f, bool valid = true) {
    Observation o;
    o.x = x;
    if (valid) o.outputs["f"] = f;
    o.valid = valid;
    if (!valid) o.reason = "no beam";
    return o;
}

void run(Agent& agent, int evaluations, int q, double (*f)(const std::vector<double>&)) {
    while (agent.num_observations() < evaluations) {
        std::vector<Observation> batch;
        for (const auto& x : agent.ask(q)) batch.push_back(observe(x, f(x)));
        agent.tell(batch);
    }
}
}  // namespace

TEST_CASE("The agent finds the optimum of a 2-D quadratic within 20 evaluations") {
    AgentOptions o;
    o.raw_candidates = 256;
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    run(agent, 20, 1, quadratic);
    const BestPoint b = agent.best_observed();
    INFO("best " << b.x[0] << ", " << b.x[1] << " f = " << b.fitness);
    CHECK(b.fitness > -1e-3);
    CHECK(std::abs(agent.best().x[0] - 0.3) < 0.05);
    CHECK(std::abs(agent.best().x[1] + 0.2) < 0.05);
}

TEST_CASE("Initialization starts at the current position, then operator points, then Sobol points") {
    AgentOptions o;
    o.operator_points = {{0.5, 0.5}};
    o.initial_points = 6;
    Agent agent(quadratic_problem(), o, {0.1, -0.4});
    o.route = false;
    Agent unrouted(quadratic_problem(), o, {0.1, -0.4});
    const auto first = unrouted.ask(3);
    CHECK(first[0] == std::vector<double>{0.1, -0.4});
    CHECK(first[1] == std::vector<double>{0.5, 0.5});
    CHECK(unrouted.last_ask().initial_design);
    for (const auto& p : unrouted.ask(3))
        for (double v : p) CHECK(std::abs(v) <= 1.0);
}

TEST_CASE("Replaying a journal through tell() resumes without repeating the initial design") {
    AgentOptions o;
    o.initial_points = 6;
    o.raw_candidates = 128;
    Agent original(quadratic_problem(), o, {0.0, 0.0});
    std::vector<Observation> journal;
    for (int b = 0; b < 2; ++b) {
        std::vector<Observation> batch;
        for (const auto& x : original.ask(2)) batch.push_back(observe(x, quadratic(x)));
        original.tell(batch);
        journal.insert(journal.end(), batch.begin(), batch.end());
    }
    // Resume after 4 of the 6 design points: the next points are design points 5 and 6.
    Agent resumed(quadratic_problem(), o, {0.0, 0.0});
    for (std::size_t i = 0; i < journal.size(); i += 2) resumed.tell({journal[i], journal[i + 1]});
    const auto a = original.ask(2);
    const auto r = resumed.ask(2);
    CHECK(a == r);
    CHECK(resumed.last_ask().initial_design);
    std::vector<Observation> batch;
    for (const auto& x : a) batch.push_back(observe(x, quadratic(x)));
    original.tell(batch);
    resumed.tell(batch);
    // Full design replayed: the next ask optimizes, on both, identically.
    const auto a2 = original.ask(2);
    const auto r2 = resumed.ask(2);
    CHECK_FALSE(resumed.last_ask().initial_design);
    CHECK(a2 == r2);
    CHECK(resumed.num_batches() == 3);
}

TEST_CASE("Inactive DOFs are held at their current value and still recorded") {
    Problem p = quadratic_problem();
    p.dofs.push_back(dof("z", -5.0, 5.0));
    p.dofs.back().active = false;
    AgentOptions o;
    o.initial_points = 4;
    o.raw_candidates = 128;
    Agent agent(p, o, {0.0, 0.0, 2.5});
    for (int b = 0; b < 3; ++b) {
        std::vector<Observation> batch;
        for (const auto& x : agent.ask(2)) {
            CHECK(x.size() == 3);
            CHECK(x[2] == 2.5);
            batch.push_back(observe(x, quadratic(x)));
        }
        agent.tell(batch);
    }
    for (const auto& h : agent.history()) CHECK(h.x[2] == 2.5);
}

TEST_CASE("Joint and sequential-greedy batches with the GP give q distinct points in the box") {
    for (BatchStrategy strategy : {BatchStrategy::joint, BatchStrategy::sequential_greedy}) {
        AgentOptions o;
        o.batch_strategy = strategy;
        o.initial_points = 6;
        o.raw_candidates = 128;
        o.mc_samples = 64;
        Agent agent(quadratic_problem(), o, {0.0, 0.0});
        run(agent, 6, 3, quadratic);
        const auto batch = agent.ask(4);
        INFO("strategy " << static_cast<int>(strategy));
        REQUIRE(batch.size() == 4);
        CHECK_FALSE(agent.last_ask().initial_design);
        CHECK_FALSE(agent.last_ask().fallback);
        for (std::size_t i = 0; i < 4; ++i) {
            for (double v : batch[i]) CHECK(std::abs(v) <= 1.0);
            for (std::size_t k = i + 1; k < 4; ++k)
                CHECK(std::hypot(batch[i][0] - batch[k][0], batch[i][1] - batch[k][1]) > 1e-3);
        }
        CHECK(agent.last_ask().route_seconds_routed <= agent.last_ask().route_seconds_given + 1e-12);
    }
}

TEST_CASE(
    "A Kriging-believer batch starts with the one-point proposal and conditions the rest on fantasies") {
    AgentOptions o;
    o.initial_points = 6;
    o.raw_candidates = 128;
    o.route = false;
    o.batch_strategy = BatchStrategy::kriging_believer;
    Agent kb(quadratic_problem(), o, {0.0, 0.0});
    Agent single(quadratic_problem(), o, {0.0, 0.0});
    run(kb, 6, 3, quadratic);
    run(single, 6, 3, quadratic);
    const auto batch = kb.ask(3);
    const auto one = single.ask(1);
    REQUIRE(batch.size() == 3);
    CHECK_FALSE(kb.last_ask().fallback);
    CHECK(batch[0][0] == Approx(one[0][0]).margin(1e-9));
    CHECK(batch[0][1] == Approx(one[0][1]).margin(1e-9));
    // The fantasy lowers the variance at the first point, so the second one moves.
    CHECK(std::hypot(batch[0][0] - batch[1][0], batch[0][1] - batch[1][1]) > 1e-6);
}

TEST_CASE("A max step per DOF keeps proposals within reach of the current position") {
    AgentOptions o;
    o.initial_points = 5;
    o.raw_candidates = 128;
    o.max_step = {0.1, 0.2};
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    run(agent, 5, 1, quadratic);
    for (int i = 0; i < 3; ++i) {
        const std::vector<double> here = agent.current_position();
        const auto x = agent.ask(1).front();
        CHECK(std::abs(x[0] - here[0]) <= 0.1 + 1e-9);
        CHECK(std::abs(x[1] - here[1]) <= 0.2 + 1e-9);
        agent.tell(observe(x, quadratic(x)));
    }
}

TEST_CASE("The evaluation budget ends the run at the budget, not before") {
    AgentOptions o;
    o.initial_points = 4;
    o.stop.max_evaluations = 6;
    o.raw_candidates = 64;
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    run(agent, 4, 2, quadratic);
    CHECK_FALSE(agent.converged().converged);
    run(agent, 6, 2, quadratic);
    const ConvergenceStatus c = agent.converged();
    CHECK(c.converged);
    CHECK(c.reason == StopReason::max_evaluations);
    CHECK(std::string(to_string(c.reason)) == "max_evaluations");
}

TEST_CASE("The wall-clock budget uses the injected clock") {
    double now = 100.0;
    AgentOptions o;
    o.stop.max_evaluations = 0;
    o.stop.wall_clock_s = 30.0;
    o.clock = [&now] { return now; };
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    now = 129.0;
    CHECK_FALSE(agent.converged().converged);
    now = 130.0;
    CHECK(agent.converged().reason == StopReason::wall_clock);
}

TEST_CASE("Plateau fires after k optimization batches without improvement on a flat objective") {
    AgentOptions o;
    o.initial_points = 4;
    o.raw_candidates = 64;
    o.stop.max_evaluations = 0;
    o.stop.plateau_batches = 2;
    o.stop.plateau_tolerance = 1e-6;
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    auto flat = [](const std::vector<double>& x) { return x[0] > 0.9 ? 1.0 : 0.0; };
    int batches_after_design = 0;
    while (!agent.converged().converged && batches_after_design < 10) {
        std::vector<Observation> batch;
        const auto xs = agent.ask(2);
        const bool design = agent.last_ask().initial_design;
        for (const auto& x : xs) batch.push_back(observe(x, std::min(flat(x), 0.0)));
        agent.tell(batch);
        if (!design) ++batches_after_design;
        if (batches_after_design < 2) CHECK_FALSE(agent.converged().converged);
    }
    CHECK(agent.converged().reason == StopReason::plateau);
    CHECK(batches_after_design == 2);
}

TEST_CASE("Exhausted acquisition fires when no point is expected to beat the noise") {
    AgentOptions o;
    o.initial_points = 6;
    o.raw_candidates = 64;
    o.acquisition = AcquisitionKind::log_expected_improvement;
    o.stop.max_evaluations = 0;
    o.stop.exhausted_batches = 2;
    o.stop.exhausted_fraction = 1e6;  // any EI counts as exhausted: fires exactly after 2 optimization asks
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    run(agent, 6, 2, quadratic);
    CHECK_FALSE(agent.converged().converged);
    run(agent, 8, 2, quadratic);
    CHECK_FALSE(agent.converged().converged);
    run(agent, 10, 2, quadratic);
    CHECK(agent.converged().reason == StopReason::exhausted_acquisition);
}

TEST_CASE("Invalid readings are recorded with their reason, and the history exports to CSV and JSON") {
    AgentOptions o;
    o.initial_points = 6;
    o.raw_candidates = 64;
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    for (int b = 0; b < 4; ++b) {
        std::vector<Observation> batch;
        for (const auto& x : agent.ask(2))
            batch.push_back(x[0] < -0.5 ? observe(x, 0, false) : observe(x, quadratic(x)));
        agent.tell(batch);
    }
    REQUIRE(agent.history().size() == 8);
    const std::string csv = agent.history_csv();
    CHECK(csv.rfind("index,batch,time,x,y,f,valid,reason,fitness\n", 0) == 0);
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 9);
    const std::string json = agent.history_json();
    CHECK(json.front() == '[');
    CHECK(json.find("\"batch\":3") != std::string::npos);
    for (const auto& h : agent.history()) {
        CHECK(h.batch == h.index / 2);
        if (!h.valid) {
            CHECK(h.reason == "no beam");
            CHECK(std::isnan(h.fitness));
        }
    }
}

TEST_CASE("tell() rejects a NaN readback or a missing output and records nothing") {
    Agent agent(quadratic_problem(), {}, {0.0, 0.0});
    CHECK_THROWS_AS(agent.tell(observe({NAN, 0.0}, 1.0)), InvalidInput);
    Observation missing;
    missing.x = {0.0, 0.0};
    CHECK_THROWS_AS(agent.tell(missing), InvalidInput);
    CHECK(agent.num_observations() == 0);
    CHECK_THROWS_AS(make_observation(agent.problem(), {{"x", 0.0}}, {}, true), InvalidInput);
    const Observation named = make_observation(agent.problem(), {{"x", 0.1}, {"y", 0.2}}, {{"f", 1.0}}, true);
    CHECK(named.x == std::vector<double>{0.1, 0.2});
}

TEST_CASE("An outcome constraint keeps the best point and the search inside the feasible region") {
    Problem p = quadratic_problem();
    Objective g;
    g.name = "g";
    g.target = Target::interval;
    g.upper = 0.0;  // g = x - 0.1 <= 0: the unconstrained optimum x = 0.3 is infeasible
    p.objectives.push_back(g);
    AgentOptions o;
    o.initial_points = 6;
    o.raw_candidates = 256;
    Agent agent(p, o, {0.0, 0.0});
    while (agent.num_observations() < 20) {
        const auto x = agent.ask(1).front();
        Observation obs = observe(x, quadratic(x));
        obs.outputs["g"] = x[0] - 0.1;
        agent.tell(obs);
    }
    const BestPoint b = agent.best_observed();
    REQUIRE(b.index >= 0);
    CHECK(b.x[0] <= 0.1);
    CHECK(b.fitness > -0.04 - 0.01);  // the constrained optimum is (0.1, -0.2) with f = -0.04
    CHECK(agent.best().x[0] <= 0.1);
}

TEST_CASE("A trust region keeps proposals in a box around the best point that shrinks after failures") {
    AgentOptions o;
    o.initial_points = 6;
    o.raw_candidates = 128;
    o.trust_region = true;
    o.trust_region_initial = 0.2;  // edge 0.2 of the range: +-0.2 in DOF units for a range of 2
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    run(agent, 6, 2, quadratic);
    for (int i = 0; i < 4; ++i) {
        const std::vector<double> centre = agent.best().x;
        for (const auto& x : agent.ask(2)) {
            // Edge 0.2 of the range, grown at most once by 1.5 on the way: within +-0.3 in DOF units.
            CHECK(std::abs(x[0] - centre[0]) <= 1.5 * 0.2 + 1e-9);
            CHECK(std::abs(x[1] - centre[1]) <= 1.5 * 0.2 + 1e-9);
        }
        std::vector<Observation> batch;
        // A flat objective from here on: every batch is a failure and the region shrinks.
        for (const auto& x : agent.ask(2)) batch.push_back(observe(x, -10.0));
        agent.tell(batch);
    }
    const std::vector<double> centre = agent.best().x;
    for (const auto& x : agent.ask(2)) {
        // After four failures the edge is 0.2 * 0.7^4 = 0.048 of the range: +-0.048 in DOF units.
        CHECK(std::abs(x[0] - centre[0]) <= 0.2 * std::pow(0.7, 4) + 1e-9);
        CHECK(std::abs(x[1] - centre[1]) <= 0.2 * std::pow(0.7, 4) + 1e-9);
    }
}

TEST_CASE("Refitting every k tells still conditions the models on every observation") {
    AgentOptions o;
    o.initial_points = 4;
    o.raw_candidates = 128;
    o.refit_every = 3;
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    run(agent, 16, 1, quadratic);
    CHECK(agent.best_observed().fitness > -0.02);
    // The posterior mean at the best observation matches it closely: the last points are in the model.
    CHECK(agent.best().posterior_mean == Approx(agent.best().fitness).margin(0.02));
}

TEST_CASE("last_refit reports finite, named hyperparameters that change at each refit") {
    AgentOptions o;
    o.initial_points = 4;
    o.seed = 11;
    o.kernel_selection = false;  // one kernel throughout, so the names stay (selection: below)
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    CHECK(agent.last_refit().count == 0);
    CHECK(agent.last_refit().models.empty());

    auto tell_batch = [&](int q) {
        for (const auto& x : agent.ask(q)) agent.tell(observe(x, quadratic(x)));
    };
    tell_batch(4);
    const RefitReport first = agent.last_refit();
    REQUIRE(first.count >= 1);
    REQUIRE(first.models.size() == 1);
    const ModelHyperparameters& m = first.models[0];
    CHECK(m.model == "f");
    CHECK(m.observations == 4);
    CHECK(first.observations == 4);
    CHECK(first.tell == 4);
    CHECK(std::isfinite(m.objective));
    CHECK(std::isfinite(m.log_marginal_likelihood));
    REQUIRE(!m.names.empty());
    REQUIRE(m.names.size() == m.values.size());
    for (std::size_t i = 0; i < m.values.size(); ++i) {
        CHECK(!m.names[i].empty());
        CHECK(std::isfinite(m.values[i]));
    }

    tell_batch(1);
    const RefitReport& second = agent.last_refit();
    CHECK(second.count == first.count + 1);
    CHECK(second.tell == 5);
    REQUIRE(second.models.size() == 1);
    CHECK(second.models[0].observations == 5);
    CHECK(second.models[0].names == m.names);
    CHECK(second.models[0].values != m.values);  // refit on new data moves the optimum
}

TEST_CASE("last_refit is unchanged by a tell that only conditions the models") {
    AgentOptions o;
    o.initial_points = 3;
    o.refit_every = 2;
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    agent.tell(observe({0.1, 0.1}, quadratic({0.1, 0.1})));  // tell 1: the fresh GP is fitted
    REQUIRE(agent.last_refit().count == 1);
    agent.tell(observe({-0.5, 0.4}, quadratic({-0.5, 0.4})));  // tell 2: refit
    REQUIRE(agent.last_refit().count == 2);
    agent.tell(observe({0.7, -0.6}, quadratic({0.7, -0.6})));  // tell 3: condition only
    CHECK(agent.last_refit().count == 2);
    CHECK(agent.last_refit().tell == 2);
}

TEST_CASE("Cost-aware EI in the agent trades improvement for travel time and still optimizes") {
    // y moves 50 times slower than x: EI per second of travel should keep most moves short in y.
    // Only the moves the acquisition chose count: the 4 design points are the same in both runs
    // and their travel (149 s here) would otherwise dominate the comparison.
    Problem p = quadratic_problem();
    p.dofs[1].speed = 0.02;
    auto travel = [](const Agent& agent) {
        double seconds = 0.0;
        const auto& h = agent.history();
        for (std::size_t i = 4; i < h.size(); ++i)
            seconds += std::max(std::abs(h[i].x[0] - h[i - 1].x[0]) / 1.0,
                                std::abs(h[i].x[1] - h[i - 1].x[1]) / 0.02);
        return seconds;
    };
    double seconds[2] = {0.0, 0.0};
    double best[2] = {0.0, 0.0};
    for (int cost_aware = 0; cost_aware < 2; ++cost_aware) {
        AgentOptions o;
        o.raw_candidates = 256;
        o.cost_aware = cost_aware == 1;
        o.acquisition = AcquisitionKind::expected_improvement;
        Agent agent(p, o, {0.0, 0.0});
        run(agent, 20, 1, quadratic);
        seconds[cost_aware] = travel(agent);
        best[cost_aware] = agent.best_observed().fitness;
        // The design phase is the same for both; afterwards ask() reports the move it proposes.
        CHECK(agent.last_ask().route_seconds_routed > 0.0);
    }
    INFO("travel: plain EI " << seconds[0] << " s, cost-aware " << seconds[1] << " s; best " << best[0]
                             << ", " << best[1]);
    CHECK(seconds[1] < 0.5 * seconds[0]);
    CHECK(best[1] > -0.05);  // still close to the optimum (0 at (0.3, -0.2)) after 20 evaluations
}

namespace {
// A narrow ridge along the diagonal x = y: coupled DOFs, which only a rotated kernel models well.
double diagonal_ridge(const std::vector<double>& x) {
    const double u = (x[0] - x[1]) / std::sqrt(2.0), v = (x[0] + x[1]) / std::sqrt(2.0);
    return -(u * u) / 0.02 - 0.5 * v * v;
}
// Separable, one short and one long lengthscale along the axes: nothing for a rotation to find.
double axis_aligned(const std::vector<double>& x) {
    return std::cos(3.0 * x[0]) + 0.3 * x[1];
}

bool has_skew(const ModelHyperparameters& m) {
    for (const auto& n : m.names)
        if (n.rfind("skew", 0) == 0) return true;
    return false;
}

ModelHyperparameters model_after(double (*f)(const std::vector<double>&), int n, bool selection) {
    AgentOptions o;
    o.initial_points = n;
    o.seed = 5;
    o.kernel_selection = selection;
    Agent agent(quadratic_problem(), o, {0.0, 0.0});
    run(agent, n, 1, f);
    REQUIRE(agent.last_refit().models.size() == 1);
    return agent.last_refit().models[0];
}
}  // namespace

TEST_CASE("Kernel selection keeps the rotations where the DOFs are coupled and drops them where not") {
    // The same designs; the selection compares the fitted latent GP with its S = 0 restriction by
    // leave-one-out prediction.
    CHECK(has_skew(model_after(diagonal_ridge, 24, true)));
    CHECK_FALSE(has_skew(model_after(axis_aligned, 24, true)));
    // Without selection the latent kernel is always used.
    CHECK(has_skew(model_after(axis_aligned, 24, false)));
}

TEST_CASE(
    "Kernel selection charges the rotations: an axis-aligned bump in six DOFs keeps ARD at every tell") {
    // 15 skew entries fitted to the same points that leave-one-out then scores flatter the latent
    // kernel; without the penalty of 1 nat per entry it won every one of these 9 tells (and on 5
    // other seeds), with it none.
    Problem p;
    for (const char* name : {"x0", "x1", "x2", "x3", "x4", "x5"}) p.dofs.push_back(dof(name, 0.0, 1.0));
    Objective f;
    f.name = "f";
    p.objectives = {f};
    auto bump = [](const std::vector<double>& x) {
        const double a[6] = {3, 6, 10, 4, 8, 5}, c[6] = {0.3, 0.6, 0.45, 0.7, 0.35, 0.55};
        double r = 0.0;
        for (int j = 0; j < 6; ++j) r += a[j] * (x[j] - c[j]) * (x[j] - c[j]);
        return std::exp(-r);
    };
    Agent agent(p, AgentOptions{}, std::vector<double>(6, 0.5));
    int tells = 0;
    while (agent.num_observations() < 36) {
        std::vector<Observation> batch;
        for (const auto& x : agent.ask(4)) batch.push_back(observe(x, bump(x)));
        agent.tell(batch);
        ++tells;
        INFO("tell " << tells);
        REQUIRE(agent.last_refit().models.size() == 1);
        CHECK_FALSE(has_skew(agent.last_refit().models[0]));
    }
}
