#include "twin/problem.h"

#include <catch2/catch.hpp>

using namespace alignd::twin;

TEST_CASE("A variant becomes an alignment problem with its bounds, dynamics and coupling groups") {
    const Variant v = make_variant("tes8");
    const alignd::Problem p = make_problem(v);
    REQUIRE(p.num_dofs() == 8);
    for (std::size_t i = 0; i < v.dim(); ++i) {
        CHECK(p.dofs[i].name == v.dofs[i].name);
        CHECK(p.dofs[i].lower == v.dofs[i].search_lo);
        CHECK(p.dofs[i].upper == v.dofs[i].search_hi);
        CHECK(p.dofs[i].speed == v.dofs[i].velo);
    }
    CHECK(p.dofs[p.dof_index("tor_pitch")].group == p.dofs[p.dof_index("tor_trans")].group);
    CHECK(p.dofs[p.dof_index("tor_yaw")].group == p.dofs[p.dof_index("tor_htrans")].group);
    CHECK(p.dofs[p.dof_index("kbv_pitch")].group == "kbv");
    CHECK(p.dofs[p.dof_index("kbh_trans")].group == "kbh");
    CHECK(p.objective_index("flux") == 0);
    CHECK(p.objectives[p.objective_index("sigma_y")].target == alignd::Target::minimize);
}
