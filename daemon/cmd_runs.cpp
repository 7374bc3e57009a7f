// alignd runs [--data DIR]: every run in the journal, one line each.
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "daemon/args.h"
#include "daemon/commands.h"
#include "daemon/journal/journal.h"
#include "daemon/paths.h"

namespace alignd::daemon {

int cmd_runs(const std::vector<std::string>& argv) {
    const Args args(argv, {"data"});
    const auto db = journal_path(data_dir(args.get("data")));
    if (!std::filesystem::exists(db)) throw JournalError("no journal at " + db.string());
    const Journal journal(db);
    for (const auto& r : journal.runs()) {
        const std::time_t t = static_cast<std::time_t>(r.started);
        char when[32];
        std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", std::gmtime(&t));
        std::cout << r.id << "  " << when << "Z  " << r.problem << "  " << r.status << "  "
                  << journal.samples(r.id).size() << " samples  " << r.message << "\n";
    }
    return 0;
}

}  // namespace alignd::daemon
