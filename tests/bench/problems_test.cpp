#include <catch2/catch.hpp>
#include <cmath>

#include "bench/problems/bench_problem.h"
#include "core/error.h"

using namespace alignd::bench;

TEST_CASE("Benchmark problems reach their published maxima at the published optimizers") {
    CHECK(make_bench_problem("himmelblau")->evaluate({3.0, 2.0}, 0).true_fitness ==
          Approx(0.0).margin(1e-12));
    CHECK(make_bench_problem("branin")->evaluate({M_PI, 2.275}, 0).true_fitness ==
          Approx(-0.397887).epsilon(1e-6));
    CHECK(make_bench_problem("hartmann6")
              ->evaluate({0.20169, 0.150011, 0.476874, 0.275332, 0.311652, 0.6573}, 0)
              .true_fitness == Approx(3.32237).epsilon(1e-5));
    for (const char* name : {"b4", "b8"}) {
        const auto p = make_bench_problem(name);
        const int d = p->problem().num_dofs();
        std::vector<double> c(d);
        for (int j = 0; j < d; ++j) c[j] = 0.35 * std::sin(1.3 * j + 0.4);
        const BenchEvaluation e = p->evaluate(c, 0);
        CHECK(e.valid);
        CHECK(e.true_fitness == Approx(2.0 * std::log(20.0)));
        CHECK(p->optimum() == Approx(5.99146).epsilon(1e-6));
        CHECK(std::log(e.outputs.at("flux")) - std::log(e.outputs.at("sigma_x")) -
                  std::log(e.outputs.at("sigma_y")) ==
              Approx(e.true_fitness));
    }
}

TEST_CASE("B4 loses the beam where the flux drops below 0.01 and reports no outputs there") {
    const auto p = make_bench_problem("b4");
    const BenchEvaluation e = p->evaluate({1.0, 1.0, 1.0, 1.0}, 0);
    CHECK_FALSE(e.valid);
    CHECK(e.outputs.empty());
    CHECK(std::isnan(e.true_fitness));
}

TEST_CASE("Noisy B8 perturbs each log output by seeded noise of standard deviation 0.02") {
    const auto noisy = make_bench_problem("b8-noisy");
    const auto clean = make_bench_problem("b8");
    const std::vector<double> x(8, 0.1);
    const BenchEvaluation a = noisy->evaluate(x, 7), b = noisy->evaluate(x, 7), c = clean->evaluate(x, 7);
    CHECK(a.fitness == b.fitness);
    CHECK(a.true_fitness == Approx(c.true_fitness));
    double sum2 = 0.0;
    const int n = 2000;
    for (int s = 0; s < n; ++s) {
        const double r = std::log(noisy->evaluate(x, s).outputs.at("flux")) - std::log(c.outputs.at("flux"));
        sum2 += r * r;
    }
    CHECK(std::sqrt(sum2 / n) == Approx(0.02).epsilon(0.1));
}

TEST_CASE("The problem table names every problem and rejects unknown names") {
    CHECK(bench_problems().size() >= 7);
    for (const auto& e : bench_problems()) CHECK(e.make()->name() == e.name);
    CHECK_THROWS_AS(make_bench_problem("nope"), alignd::InvalidInput);
    // The centre of the box is the gap reference: gap 1 there, 0 at the optimum.
    const auto h = make_bench_problem("himmelblau");
    CHECK(h->normalized_gap(h->evaluate(h->centre(), 0).true_fitness) == Approx(1.0));
    CHECK(h->normalized_gap(0.0) == Approx(0.0));
}
