// alignd panel CONFIG [--out FILE] [--camera PREFIX] [--macro NAME=VALUE]: a Phoebus Display
// Builder panel for that beamline, its DOFs and objectives by name.
#include <fstream>
#include <iostream>

#include "daemon/args.h"
#include "daemon/commands.h"
#include "daemon/panel/panel.h"
#include "daemon/service/problem_set.h"

namespace alignd::daemon {

int cmd_panel(const std::vector<std::string>& argv) {
    const Args args(argv, {"out", "camera", "macro"});
    if (args.positional().size() != 1) {
        std::cerr << "usage: alignd panel CONFIG [--out FILE] [--camera PREFIX] [--macro NAME=VALUE]\n";
        return 2;
    }
    std::map<std::string, std::string> macros;
    for (const auto& m : args.all("macro")) config::parse_macro_argument(m, macros);
    const auto problems = load_problems({args.positional()[0]}, macros);
    const config::Beamline& b = problems.front()->beamline;
    PvLayout layout;
    layout.prefix = b.prefix;
    for (const auto& d : b.dofs) {
        layout.dofs.push_back(d.name);
        layout.dof_units.push_back(d.units);
    }
    for (const auto& o : b.objectives) layout.objectives.push_back(o.name);
    PanelOptions o;
    o.title = "alignd: " + b.name;
    o.prefix = b.prefix;
    if (const auto cam = args.get("camera")) {
        o.camera = *cam;
    } else if (!b.cameras.empty()) {
        const std::string& array = b.cameras.front().pvs.array;
        o.camera = array.size() > 9 && array.compare(array.size() - 9, 9, "ArrayData") == 0
                       ? array.substr(0, array.size() - 9)
                       : array;
    }
    const std::string text = generate_panel(layout, o);
    const std::string out = args.get_or("out", problems.front()->name + ".bob");
    std::ofstream f(out);
    f << text;
    if (!f) throw Error("cannot write " + out);
    std::cout << out << "\n";
    return 0;
}

}  // namespace alignd::daemon
