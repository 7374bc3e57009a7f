#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "daemon/panel/panel.h"
#include "daemon/service/pv_layout.h"
#include "tests/daemon/panel/xml_tree.h"
#include "tests/support/subprocess.h"

using namespace alignd::daemon;
using alignd::test::XmlNode;

namespace {

std::string read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Every PV name a Display Builder file refers to (pv_name, x_pv, y_pv), except the action's
// $(pv_name) back-reference to its widget.
std::vector<std::string> pv_names(const XmlNode& root) {
    std::vector<std::string> out;
    root.visit([&](const XmlNode& n) {
        if ((n.tag == "pv_name" || n.tag == "x_pv" || n.tag == "y_pv") && !n.text.empty() &&
            n.text != "$(pv_name)")
            out.push_back(n.text);
    });
    return out;
}

// Checks the Display Builder structure and that each PV is the daemon's ($(P) + a served name) or
// the camera's ($(CAM)...). Returns the number of PVs checked.
int check_panel(const std::string& text, const PvLayout& layout) {
    auto root = alignd::test::XmlReader(text).parse();
    REQUIRE(root->tag == "display");
    REQUIRE(root->attribute("version"));
    CHECK(*root->attribute("version") == "2.0.0");
    int widgets = 0;
    std::set<std::string> types;
    root->visit([&](const XmlNode& n) {
        if (n.tag != "widget") return;
        ++widgets;
        REQUIRE(n.attribute("type"));
        CHECK(n.attribute("version"));
        types.insert(*n.attribute("type"));
    });
    CHECK(widgets > 10);
    for (const char* t : {"action_button", "textupdate", "xyplot", "image", "label"})
        CHECK(types.count(t) == 1);

    PvLayout served = layout;
    served.prefix = "$(P)";
    std::set<std::string> daemon;
    for (const auto& spec : control_pvs(served)) daemon.insert(spec.name);
    const auto names = pv_names(*root);
    for (const auto& n : names) {
        INFO(n);
        CHECK((daemon.count(n) == 1 || n.rfind("$(CAM)", 0) == 0));
    }
    std::set<std::string> used(names.begin(), names.end());
    for (const char* must :
         {"$(P)Start", "$(P)Stop", "$(P)Pause", "$(P)State", "$(P)LongMessage", "$(P)Evaluations",
          "$(P)Fitness", "$(P)BestFitness", "$(P)FitnessHistory", "$(CAM)ArrayData"})
        CHECK(used.count(must) == 1);
    return static_cast<int>(names.size());
}

}  // namespace

TEST_CASE("The XML reader used by the panel tests rejects what is not well-formed") {
    CHECK_NOTHROW(alignd::test::XmlReader("<?xml version=\"1.0\"?><a x=\"1\"><b/>t&amp;</a>").parse());
    CHECK_THROWS(alignd::test::XmlReader("<a><b></a></b>").parse());
    CHECK_THROWS(alignd::test::XmlReader("<a x=1></a>").parse());
    CHECK_THROWS(alignd::test::XmlReader("<a>&nbsp;</a>").parse());
    CHECK_THROWS(alignd::test::XmlReader("<a></a><b></b>").parse());
}

TEST_CASE("Every .bob under panels/ is Display Builder XML naming only the daemon's and the camera's PVs") {
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(alignd::test::source("panels"))) {
        if (e.path().extension() != ".bob") continue;
        INFO(e.path().string());
        ++files;
        CHECK(check_panel(read(e.path().string()), PvLayout{}) > 10);
    }
    CHECK(files >= 1);
}

TEST_CASE("A generated panel has a row per DOF and objective, each naming a PV the daemon serves") {
    PvLayout l;
    l.prefix = "TWIN:ALIGN:";
    l.dofs = {"kbv_pitch", "kbv_trans", "kbh_pitch", "kbh_trans"};
    l.objectives = {"flux", "sigma_x", "sigma_y"};
    PanelOptions o;
    o.title = "KB <mirrors> & co";
    o.prefix = l.prefix;
    o.camera = "TWIN:cam1:image1:";
    const std::string text = generate_panel(l, o);
    // 4 buttons, Config, 9 status rows, 2 traces, the image; 2 per DOF; 1 per objective.
    CHECK(check_panel(text, l) == 17 + 4 * 2 + 3);
    CHECK_THAT(text, Catch::Contains("$(P)kbh_trans:Best"));
    CHECK_THAT(text, Catch::Contains("<P>TWIN:ALIGN:</P>"));
    CHECK_THAT(text, Catch::Contains("KB &lt;mirrors&gt; &amp; co"));
}

TEST_CASE("alignd panel writes a panel for the twin's kb4 example with its DOFs by name") {
    const auto dir = alignd::test::scratch_dir("panel-cmd");
    alignd::test::Subprocess cmd(
        {alignd::test::binary("daemon/alignd"), "panel",
         alignd::test::source("config/examples/twin-kb4.yaml"), "--out", dir + "/kb4.bob"},
        {}, dir + "/out.log");
    REQUIRE(cmd.wait(std::chrono::seconds(30)) == 0);
    const std::string text = read(dir + "/kb4.bob");
    PvLayout l;
    l.dofs = {"kbv_pitch", "kbv_trans", "kbh_pitch", "kbh_trans"};
    l.objectives = {"flux", "sigma_x", "sigma_y"};
    CHECK(check_panel(text, l) == 17 + 4 * 2 + 3);
    CHECK_THAT(text, Catch::Contains("<P>TWIN:ALIGN:</P>"));
    CHECK_THAT(text, Catch::Contains("<CAM>TWIN:image1:</CAM>"));
}
