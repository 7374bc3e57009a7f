// alignd report RUN [--data DIR] [--out FILE]: rebuilds the run's report.html from the journal.
#include <filesystem>
#include <iostream>

#include "daemon/commands.h"
#include "daemon/paths.h"
#include "daemon/report/report.h"
#include "daemon/run_ref.h"

namespace alignd::daemon {

int cmd_report(const std::vector<std::string>& argv) {
    const auto c = parse_run_command(argv, "report", "FILE");
    if (!c) return 2;
    const std::filesystem::path out = c->out.value_or((run_dir(c->data, c->run) / "report.html").string());
    write_report(*c->journal, c->run, out);
    std::cout << out.string() << "\n";
    return 0;
}

}  // namespace alignd::daemon
