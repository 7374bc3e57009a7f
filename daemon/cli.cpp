#include "daemon/cli.h"

#include <exception>
#include <iostream>

#include "daemon/cmd_analyze.h"
#include "daemon/cmd_ask_tell.h"
#include "daemon/cmd_check.h"
#include "daemon/commands.h"
#include "epics/client.h"

#ifndef ALIGND_VERSION
#define ALIGND_VERSION "0.0.0"
#endif

namespace alignd::daemon {
namespace {

int cmd_version(const std::vector<std::string>&) {
    std::cout << "alignd " << ALIGND_VERSION << " (Channel Access " << epics::libca_version() << ")\n";
    return 0;
}

void usage(std::ostream& os) {
    os << "usage: alignd <command> [options]\n\ncommands:\n";
    for (const auto& c : subcommands())
        os << "  " << c.name << std::string(14 - std::min<std::size_t>(13, c.name.size()), ' ') << c.summary
           << "\n";
}

}  // namespace

const std::vector<Subcommand>& subcommands() {
    static const std::vector<Subcommand> table{
        {"version", "print the version", cmd_version},
        {"check", "validate a configuration, connect every PV it names and report", cmd_check},
        {"ask-tell", "serve the agent over JSON lines on stdin/stdout, without EPICS", cmd_ask_tell},
        {"demo", "run a full alignment on the embedded digital twin", cmd_demo},
        {"run", "run the service in the foreground (as systemd does)", cmd_run},
        {"runs", "list the runs in the journal", cmd_runs},
        {"export", "write a run's samples as CSV and JSON", cmd_export},
        {"report", "rebuild a run's report.html from the journal", cmd_report},
        {"panel", "generate a Phoebus panel for a beamline config", cmd_panel},
        {"analyze", "analyse a saved beam image (PNG, TIFF, .npy); prints one JSON object", cmd_analyze},
    };
    return table;
}

int run_cli(int argc, char** argv) {
    if (argc < 2 || std::string_view(argv[1]) == "help" || std::string_view(argv[1]) == "--help") {
        usage(argc < 2 ? std::cerr : std::cout);
        return argc < 2 ? 2 : 0;
    }
    const std::string_view name = argv[1];
    std::vector<std::string> args(argv + 2, argv + argc);
    for (const auto& c : subcommands()) {
        if (c.name != name) continue;
        try {
            return c.run(args);
        } catch (const std::exception& e) {
            std::cerr << "alignd " << name << ": " << e.what() << "\n";
            return 1;
        }
    }
    std::cerr << "alignd: unknown command '" << name << "'\n";
    usage(std::cerr);
    return 2;
}

}  // namespace alignd::daemon
