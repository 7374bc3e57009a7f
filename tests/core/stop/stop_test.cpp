#include <catch2/catch.hpp>

#include "core/stop/exhausted_acquisition.h"
#include "core/stop/max_evaluations.h"
#include "core/stop/plateau.h"
#include "core/stop/wall_clock.h"

using namespace alignd::stop;

TEST_CASE("The evaluation budget fires at the budget and not one evaluation before") {
    RunState s;
    s.evaluations = 29;
    CHECK_FALSE(max_evaluations(s, 30));
    s.evaluations = 30;
    CHECK(max_evaluations(s, 30));
    CHECK_FALSE(max_evaluations(s, 0));
}

TEST_CASE("The wall-clock budget fires once the elapsed time reaches it") {
    RunState s;
    s.elapsed_s = 59.9;
    CHECK_FALSE(wall_clock(s, 60.0));
    s.elapsed_s = 60.0;
    CHECK(wall_clock(s, 60.0));
    CHECK_FALSE(wall_clock(s, 0.0));
}

TEST_CASE("Plateau fires after k batches without improvement beyond the tolerance, not before") {
    RunState s;
    s.best_after_batch = {1.0, 1.5, 1.5005, 1.5008};
    CHECK_FALSE(plateau(s, 3, 1e-3));  // 1.5008 - 1.0: still improving over 3 batches
    s.best_after_batch.push_back(1.5009);
    CHECK(plateau(s, 3, 1e-3));  // 1.5009 - 1.5 < 1e-3
    CHECK_FALSE(plateau(s, 3, 1e-4));
    CHECK_FALSE(plateau(s, 0, 1e-3));
    RunState young;
    young.best_after_batch = {1.0, 1.0};
    CHECK_FALSE(plateau(young, 2, 1e-3));  // needs k batches after the initial design
}

TEST_CASE("Exhausted acquisition fires only after k consecutive asks below the fraction") {
    RunState s;
    s.ei_over_noise = {5.0, 0.05, 0.02};
    CHECK_FALSE(exhausted_acquisition(s, 3, 0.1));
    s.ei_over_noise.push_back(0.01);
    CHECK(exhausted_acquisition(s, 3, 0.1));
    s.ei_over_noise.push_back(0.5);
    CHECK_FALSE(exhausted_acquisition(s, 3, 0.1));
}
