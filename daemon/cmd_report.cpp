// alignd report RUN [--data DIR] [--out FILE]: rebuilds the run's report.html from the journal.
#include <filesystem>
#include <iostream>

#include "daemon/args.h"
#include "daemon/commands.h"
#include "daemon/paths.h"
#include "daemon/report/report.h"
#include "daemon/run_ref.h"

namespace alignd::daemon {

int cmd_report(const std::vector<std::string>& argv) {
    const Args args(argv, {"data", "out"});
    if (args.positional().size() != 1) {
        std::cerr << "usage: alignd report RUN [--data DIR] [--out FILE]   (RUN: a number or 'last')\n";
        return 2;
    }
    const auto data = data_dir(args.get("data"));
    const auto db = journal_path(data);
    if (!std::filesystem::exists(db)) throw JournalError("no journal at " + db.string());
    const Journal journal(db);
    const std::int64_t run = resolve_run(journal, args.positional()[0]);
    const std::filesystem::path out = args.get_or("out", (run_dir(data, run) / "report.html").string());
    write_report(journal, run, out);
    std::cout << out.string() << "\n";
    return 0;
}

}  // namespace alignd::daemon
