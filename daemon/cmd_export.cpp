// alignd export RUN [--data DIR] [--out DIR]: the run's samples as run-N.csv and run-N.json.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "daemon/commands.h"
#include "daemon/journal/export.h"
#include "daemon/run_ref.h"

namespace alignd::daemon {

int cmd_export(const std::vector<std::string>& argv) {
    const auto c = parse_run_command(argv, "export", "DIR");
    if (!c) return 2;
    const std::filesystem::path out = c->out.value_or(".");
    std::filesystem::create_directories(out);
    const auto base = out / ("run-" + std::to_string(c->run));
    for (const auto& [ext, text] : {std::pair{".csv", export_csv(*c->journal, c->run)},
                                    std::pair{".json", export_json(*c->journal, c->run)}}) {
        const auto path = base.string() + ext;
        std::ofstream f(path);
        f << text;
        if (!f) throw Error("cannot write " + path);
        std::cout << path << "\n";
    }
    return 0;
}

}  // namespace alignd::daemon
