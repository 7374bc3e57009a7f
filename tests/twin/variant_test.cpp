#include "twin/variant.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.h"
#include "twin/optimum_search.h"

using namespace alignd::twin;

namespace {
std::vector<std::string> names(const Variant& v) {
    std::vector<std::string> n;
    for (const auto& d : v.dofs) n.push_back(d.name);
    return n;
}
}  // namespace

TEST_CASE("The variants expose the DOF names the configuration examples rely on") {
    CHECK(variant_names() == std::vector<std::string>{"kb4", "tes8"});
    CHECK(names(make_variant("kb4")) ==
          std::vector<std::string>{"kbv_pitch", "kbv_trans", "kbh_pitch", "kbh_trans"});
    CHECK(names(make_variant("tes8")) == std::vector<std::string>{"tor_pitch", "tor_trans", "tor_yaw",
                                                                  "tor_htrans", "kbv_pitch", "kbv_trans",
                                                                  "kbh_pitch", "kbh_trans"});
    CHECK_THROWS_AS(make_variant("atf4"), alignd::InvalidInput);
    CHECK_THROWS_AS(make_variant("kb4").index_of("kbv_yaw"), alignd::InvalidInput);
}

TEST_CASE(
    "Every DOF's search box lies inside its hard limits and the KB mirrors are misaligned by up to 0.05") {
    for (const auto& name : variant_names()) {
        const Variant v = make_variant(name);
        REQUIRE(v.optimum.size() == v.dim());
        for (std::size_t i = 0; i < v.dim(); ++i) {
            const DofSpec& d = v.dofs[i];
            CHECK(d.limit_lo < d.search_lo);
            CHECK(d.search_lo < d.search_hi);
            CHECK(d.search_hi < d.limit_hi);
            CHECK(v.optimum[i] >= d.search_lo);
            CHECK(v.optimum[i] <= d.search_hi);
            if (d.element != Element::toroid) {
                CHECK(std::abs(d.fiducial) <= 0.05);
                CHECK(std::abs(d.fiducial) > 0.01);
            }
        }
    }
}

TEST_CASE("DOF positions map onto element misalignments in the optics' units") {
    const Variant v = make_variant("tes8");
    std::vector<double> x(v.dim(), 0.0);
    x[v.index_of("tor_pitch")] = 2.0;    // urad
    x[v.index_of("tor_yaw")] = 0.5;      // mrad
    x[v.index_of("kbv_pitch")] = 0.131;  // mrad; fiducial 0.031
    x[v.index_of("kbh_trans")] = 0.037;  // mm; at the fiducial
    const OpticsError e = v.to_error(x);
    CHECK(e.toroid.pitch == Approx(2e-6));
    CHECK(e.toroid.yaw == Approx(5e-4));
    CHECK(e.kbv.pitch == Approx(1e-4));
    CHECK(e.kbh.trans == Approx(0.0).margin(1e-15));
    CHECK_THROWS_AS(v.to_error(std::vector<double>(3, 0.0)), alignd::InvalidInput);
}

TEST_CASE("The flux through the SSA falls to half at the recorded toroid bounds") {
    const Variant v = make_variant("tes8");
    const Optics optics;
    std::vector<double> design(v.dim());
    for (std::size_t i = 0; i < v.dim(); ++i) design[i] = v.dofs[i].fiducial;
    const double full = optics.trace(v.to_error(design)).ssa_transmission;
    for (std::size_t i = 0; i < 4; ++i) {
        const DofSpec& d = v.dofs[i];
        REQUIRE(d.element == Element::toroid);
        for (double edge : {d.search_lo, d.search_hi}) {
            std::vector<double> x = design;
            x[i] = edge;
            INFO(d.name << " at " << edge);
            CHECK(optics.trace(v.to_error(x)).ssa_transmission / full == Approx(0.5).margin(0.01));
        }
        // and the derivation reproduces them
        const auto [lo, hi] = half_flux_bounds(v, optics, i);
        CHECK(lo == Approx(d.search_lo).epsilon(0.01));
        CHECK(hi == Approx(d.search_hi).epsilon(0.01));
    }
}

TEST_CASE("The kb4 optimum is where the record says: nothing on a grid or nearby beats it") {
    const Variant v = make_variant("kb4");
    const Optics optics;
    const double recorded = true_fitness(v, optics, v.optimum);
    CHECK(recorded == Approx(v.optimum_fitness).margin(1e-6));
    SearchOptions coarse;
    coarse.grid_points = 5;
    coarse.starts = 1;
    coarse.final_step = 1e-3;
    const SearchResult grid = derive_optimum(v, optics, coarse);
    CHECK(grid.fitness <= recorded + 1e-3);
    const SearchResult local = pattern_search(v, optics, v.optimum, 0.02, 1e-3);
    CHECK(local.fitness <= recorded + 1e-3);
}

TEST_CASE(
    "The tes8 optimum is where the record says: no quasi-random design point or nearby point beats it") {
    const Variant v = make_variant("tes8");
    const Optics optics;
    const double recorded = true_fitness(v, optics, v.optimum);
    CHECK(recorded == Approx(v.optimum_fitness).margin(1e-6));
    SearchOptions coarse;
    coarse.quasi_random = 512;
    coarse.starts = 1;
    coarse.final_step = 2e-3;
    CHECK(derive_optimum(v, optics, coarse).fitness <= recorded + 1e-3);
    CHECK(pattern_search(v, optics, v.optimum, 0.01, 2e-3).fitness <= recorded + 1e-3);
    // The toroid can only add to what the KB mirrors reach alone: tes8 holds kb4's optimum.
    CHECK(v.optimum_fitness >= make_variant("kb4").optimum_fitness);
}
