// The alignd command line: one subcommand per file, dispatched from one table.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace alignd::daemon {

struct Subcommand {
    std::string_view name;
    std::string_view summary;
    // Receives the arguments after the subcommand name; returns the process exit status.
    std::function<int(const std::vector<std::string>&)> run;
};

const std::vector<Subcommand>& subcommands();

// The whole command line, as main() sees it. Catches errors at this boundary.
int run_cli(int argc, char** argv);

}  // namespace alignd::daemon
