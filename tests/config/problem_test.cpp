#include <catch2/catch.hpp>

#include <cmath>

#include "config/problem.h"
#include "tests/support/subprocess.h"

using namespace alignd::config;

namespace {

LoadOptions ask_tell() {
    LoadOptions o;
    o.mode = LoadOptions::Mode::ask_tell;
    return o;
}

const char* kText = R"Y(dofs:
  - {name: a, search: [-1, 1], group: g, speed: 2, settle: 0.5, max_step: 0.2}
  - {name: b, search: [0, 4], group: g}
  - {name: c, search: [0, 1], active: false}
objectives:
  - {name: flux, from: cam.flux, transform: log, target: max, weight: 2}
  - {name: size, from: cam.sigma_x, target: min}
  - {name: cx, from: cam.centroid_x, transform: log, target: [0, 100]}
  - {name: ratio, from: "flux / size", constraint: [0, 1000]}
agent:
  init: {points: 6, at: [{a: 0.5, b: 1}]}
  acquisition: ucb
  beta: 2.5
  batch: 2
  batch_strategy: sequential_greedy
  kernel: ard
  refit_every: 3
  fit_restarts: 0
  raw_candidates: 256
  acquisition_restarts: 4
  stop: {max_evaluations: 40, plateau: {batches: 4, tolerance: 0.05}, exhausted: {batches: 2}, wall_clock: 60}
  seed: 42
)Y";

}  // namespace

TEST_CASE("to_problem carries DOFs and objectives; interval bounds move to transformed units") {
    const Beamline b = load_text(kText, "p.yaml", ask_tell());
    const alignd::Problem p = to_problem(b, {{"b", 3.0}});
    REQUIRE(p.dofs.size() == 3);
    CHECK(p.dofs[0].lower == -1);
    CHECK(p.dofs[0].upper == 1);
    CHECK(p.dofs[0].group == "g");
    CHECK(p.dofs[0].speed == 2);
    CHECK(p.dofs[0].settle == 0.5);
    CHECK(p.dofs[1].speed == 3);  // from the motor's VELO
    CHECK(p.dofs[2].speed == 1);
    CHECK_FALSE(p.dofs[2].active);
    REQUIRE(p.objectives.size() == 3);  // the constraint-only ratio stays in config
    CHECK(p.objectives[0].target == alignd::Target::maximize);
    CHECK(p.objectives[0].transform == alignd::Transform::log);
    CHECK(p.objectives[0].weight == 2);
    CHECK(p.objectives[1].target == alignd::Target::minimize);
    CHECK(p.objectives[2].is_constraint());
    CHECK(std::isinf(p.objectives[2].lower));
    CHECK(p.objectives[2].upper == Approx(std::log(100.0)));
}

TEST_CASE("agent.kernel_selection maps to the agent and defaults to on for the latent kernel") {
    std::string text = kText;
    const std::string ard = "kernel: ard";
    text.replace(text.find(ard), ard.size(), "kernel: latent");
    const alignd::AgentOptions on = to_agent_options(load_text(text, "p.yaml", ask_tell()), {0.0, 2.0, 0.25});
    CHECK(on.kernel == alignd::KernelTransform::latent);
    CHECK(on.kernel_selection);
    text.replace(text.find("kernel: latent"), 14, "kernel: latent\n  kernel_selection: false");
    const alignd::AgentOptions off =
        to_agent_options(load_text(text, "p.yaml", ask_tell()), {0.0, 2.0, 0.25});
    CHECK_FALSE(off.kernel_selection);
}

TEST_CASE("to_agent_options maps every agent key and fills inactive DOFs of operator points") {
    const Beamline b = load_text(kText, "p.yaml", ask_tell());
    const alignd::AgentOptions o = to_agent_options(b, {0.0, 2.0, 0.25});
    CHECK(o.initial_points == 6);
    REQUIRE(o.operator_points.size() == 1);
    CHECK(o.operator_points[0] == std::vector<double>{0.5, 1.0, 0.25});
    CHECK(o.acquisition == alignd::AcquisitionKind::upper_confidence_bound);
    CHECK(o.ucb_beta == 2.5);
    CHECK(o.batch_strategy == alignd::BatchStrategy::sequential_greedy);
    CHECK(o.kernel == alignd::KernelTransform::ard);
    CHECK(o.refit_every == 3);
    CHECK(o.fit_restarts == 0);
    CHECK(o.raw_candidates == 256);
    CHECK(o.restarts == 4);
    CHECK(o.max_step == std::vector<double>{0.2, 4.0, 1.0});
    CHECK(o.stop.max_evaluations == 40);
    CHECK(o.stop.plateau_batches == 4);
    CHECK(o.stop.plateau_tolerance == 0.05);
    CHECK(o.stop.exhausted_batches == 2);
    CHECK(o.stop.exhausted_fraction == 0.1);
    CHECK(o.stop.wall_clock_s == 60);
    CHECK(o.seed == 42);
    CHECK_THROWS_AS(to_agent_options(b, {0.0}), alignd::InvalidInput);
}

TEST_CASE("to_observation orders readbacks like the DOFs and leaves constraint-only outputs out") {
    const Beamline b = load_text(kText, "p.yaml", ask_tell());
    const Assessment a = assess(b, {{"cam.flux", 500.0}, {"cam.sigma_x", 2.0}, {"cam.centroid_x", 50.0}});
    CHECK(a.values.at("ratio") == 250);
    const alignd::Observation obs = to_observation(b, {{"c", 0.1}, {"a", 0.2}, {"b", 3.0}}, a);
    CHECK(obs.x == std::vector<double>{0.2, 3.0, 0.1});
    CHECK(obs.outputs.size() == 3);
    CHECK(obs.outputs.at("flux") == 500);
    CHECK(obs.valid);
    CHECK_THROWS_WITH(to_observation(b, {{"a", 0.2}, {"b", 3.0}}, a), Catch::Contains("dof 'c'"));
    CHECK_THROWS_WITH(to_observation(b, {{"a", 0.2}, {"b", 3.0}, {"c", 0.0}, {"z", 1.0}}, a),
                      Catch::Contains("'z' is not a dof"));
}

TEST_CASE("The twin examples become valid core problems") {
    for (const char* f : {"config/examples/twin-kb4.yaml", "config/examples/twin-tes8.yaml",
                          "config/examples/bl08-kb-annotated.yaml"}) {
        INFO(f);
        LoadOptions o;
        const Beamline b = load_file(alignd::test::source(f), o);
        const alignd::Problem p = to_problem(b);
        CHECK_NOTHROW(p.validate());
        CHECK(p.num_dofs() == static_cast<int>(b.dofs.size()));
        CHECK_NOTHROW(to_agent_options(b, search_centre(b)));
    }
}
