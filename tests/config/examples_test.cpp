#include <catch2/catch.hpp>

#include <filesystem>

#include "config/beamline.h"
#include "tests/support/subprocess.h"

namespace fs = std::filesystem;
using namespace alignd::config;

namespace {

LoadOptions no_environment() {
    LoadOptions o;
    o.environment = [](const std::string&) { return std::optional<std::string>(); };
    return o;
}

}  // namespace

TEST_CASE("Every shipped example under config/examples is a valid configuration") {
    int count = 0;
    for (const auto& e : fs::recursive_directory_iterator(alignd::test::source("config/examples"))) {
        if (e.path().extension() != ".yaml" || e.path().parent_path().filename() == "site") continue;
        INFO(e.path().string());
        CHECK_NOTHROW(load_file(e.path().string(), no_environment()));
        ++count;
    }
    CHECK(count >= 3);
}

TEST_CASE("The twin examples name the twin's DOFs and its camera under the TWIN: prefix") {
    const Beamline kb4 = load_file(alignd::test::source("config/examples/twin-kb4.yaml"), no_environment());
    std::vector<std::string> names;
    for (const auto& d : kb4.dofs) names.push_back(d.name);
    CHECK(names == std::vector<std::string>{"kbv_pitch", "kbv_trans", "kbh_pitch", "kbh_trans"});
    CHECK(kb4.dofs[0].setpoint_pv() == "TWIN:kbv_pitch.VAL");
    CHECK(kb4.dofs[0].readback_pv() == "TWIN:kbv_pitch.RBV");
    REQUIRE(kb4.cameras.size() == 1);
    CHECK(kb4.cameras[0].pvs.array == "TWIN:image1:ArrayData");
    CHECK(kb4.cameras[0].pvs.width == "TWIN:cam1:ArraySize0_RBV");
    CHECK(kb4.prefix == "TWIN:ALIGN:");

    const Beamline tes8 = load_file(alignd::test::source("config/examples/twin-tes8.yaml"), no_environment());
    names.clear();
    for (const auto& d : tes8.dofs) names.push_back(d.name);
    CHECK(names == std::vector<std::string>{"tor_pitch", "tor_trans", "tor_yaw", "tor_htrans", "kbv_pitch",
                                            "kbv_trans", "kbh_pitch", "kbh_trans"});
    CHECK(tes8.name == "twin TES-like beamline (tes8)");
    CHECK(tes8.dofs[0].units == "urad");
    CHECK(tes8.dofs[4].search.hi == 0.25);
    CHECK(kb4.dofs[0].search.hi == 0.1);
    CHECK(tes8.validity.min_flux == 1000.0);  // from the shared file
    CHECK(tes8.cameras[0].roi->width == 640);
}

TEST_CASE("A -m macro on the command line renames every PV of an example") {
    LoadOptions o = no_environment();
    o.macros["P"] = "BL7:";
    const Beamline b = load_file(alignd::test::source("config/examples/twin-kb4.yaml"), o);
    CHECK(b.prefix == "BL7:ALIGN:");
    CHECK(b.dofs[3].setpoint_pv() == "BL7:kbh_trans.VAL");
    CHECK(b.cameras[0].pvs.acquire == "BL7:cam1:Acquire");
}

TEST_CASE("The annotated example maps every section: PVs by hand, include, analysis options, labels") {
    const Beamline b =
        load_file(alignd::test::source("config/examples/bl08-kb-annotated.yaml"), no_environment());
    CHECK(b.prefix == "XF:08BM{Align:KB}");
    CHECK(b.control.write_hosts == std::vector<std::string>{"xf08bm-ws1", "xf08bm-ws2", "localhost"});
    CHECK(b.control.trigger == "XF:08BM-CT{Seq}Align-Cmd");
    const Dof* bender = b.dof("hkb_bender");
    REQUIRE(bender);
    CHECK(bender->setpoint_pv() == "XF:08BM-OP{KBh:Bnd}V-SP");
    CHECK(bender->readback_pv() == "XF:08BM-OP{KBh:Bnd}V-I");
    CHECK_FALSE(bender->active);
    CHECK(b.dof("hkb_pitch")->approach == Approach::negative);
    CHECK(*b.dof("vkb_pitch")->max_step == 0.1);
    REQUIRE(b.scalar("i0"));
    CHECK(b.scalar("i0")->average == 5);
    const Camera* cam = b.camera("cam");
    REQUIRE(cam);
    CHECK(cam->analysis.border_width == 12);
    CHECK(cam->analysis.roi.width == 512);
    using alignd::imaging::Label;
    using alignd::imaging::LabelEffect;
    CHECK(cam->analysis.on(Label::multiple_spots) == LabelEffect::warn);  // the camera's own
    CHECK(cam->analysis.on(Label::too_few_pixels) == LabelEffect::warn);  // from validity.labels
    CHECK(cam->analysis.on(Label::no_beam) == LabelEffect::invalid);      // imaging's default
    CHECK(b.objective("centre_x")->target.kind == Target::Kind::interval);
    CHECK(b.objective("round")->constraint->hi == 4);
    CHECK(b.agent.init_at.size() == 1);
    CHECK(b.agent.wall_clock == 1800);
    CHECK(b.data_dir == "/var/lib/alignd/08bm");
}
