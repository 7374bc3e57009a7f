// alignd export RUN [--data DIR] [--out DIR]: the run's samples as run-N.csv and run-N.json.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "daemon/args.h"
#include "daemon/commands.h"
#include "daemon/journal/export.h"
#include "daemon/paths.h"
#include "daemon/run_ref.h"

namespace alignd::daemon {

int cmd_export(const std::vector<std::string>& argv) {
    const Args args(argv, {"data", "out"});
    if (args.positional().size() != 1) {
        std::cerr << "usage: alignd export RUN [--data DIR] [--out DIR]   (RUN: a number or 'last')\n";
        return 2;
    }
    const auto data = data_dir(args.get("data"));
    const auto db = journal_path(data);
    if (!std::filesystem::exists(db)) throw JournalError("no journal at " + db.string());
    const Journal journal(db);
    const std::int64_t run = resolve_run(journal, args.positional()[0]);
    const std::filesystem::path out = args.get_or("out", ".");
    std::filesystem::create_directories(out);
    const auto base = out / ("run-" + std::to_string(run));
    for (const auto& [ext, text] :
         {std::pair{".csv", export_csv(journal, run)}, std::pair{".json", export_json(journal, run)}}) {
        const auto path = base.string() + ext;
        std::ofstream f(path);
        f << text;
        if (!f) throw Error("cannot write " + path);
        std::cout << path << "\n";
    }
    return 0;
}

}  // namespace alignd::daemon
