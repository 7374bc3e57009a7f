#include "daemon/run_ref.h"

#include <cstdlib>
#include <iostream>

#include "daemon/args.h"
#include "daemon/paths.h"

namespace alignd::daemon {

std::int64_t resolve_run(const Journal& journal, const std::string& ref) {
    if (ref == "last") {
        const auto runs = journal.runs();
        if (runs.empty()) throw JournalError("journal " + journal.path().string() + " holds no run yet");
        return runs.back().id;
    }
    char* end = nullptr;
    const long long id = std::strtoll(ref.c_str(), &end, 10);
    if (end == ref.c_str() || *end != '\0' || id <= 0)
        throw InvalidInput("RUN must be a run number or 'last', not '" + ref + "'");
    return journal.run(id).id;
}

std::optional<RunCommand> parse_run_command(const std::vector<std::string>& argv, const std::string& command,
                                            const std::string& out_name) {
    const Args args(argv, {"data", "out"});
    if (args.positional().size() != 1) {
        std::cerr << "usage: alignd " << command << " RUN [--data DIR] [--out " << out_name
                  << "]   (RUN: a number or 'last')\n";
        return std::nullopt;
    }
    RunCommand c;
    c.data = data_dir(args.get("data"));
    const auto db = journal_path(c.data);
    if (!std::filesystem::exists(db)) throw JournalError("no journal at " + db.string());
    c.journal = std::make_unique<const Journal>(db);
    c.run = resolve_run(*c.journal, args.positional()[0]);
    c.out = args.get("out");
    return c;
}

}  // namespace alignd::daemon
