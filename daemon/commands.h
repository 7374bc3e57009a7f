// The subcommands, one per file (daemon/cmd_<name>.cpp); daemon/cli.cpp lists them in one table.
#pragma once

#include <string>
#include <vector>

namespace alignd::daemon {

int cmd_run(const std::vector<std::string>& args);
int cmd_demo(const std::vector<std::string>& args);
int cmd_export(const std::vector<std::string>& args);
int cmd_report(const std::vector<std::string>& args);
int cmd_panel(const std::vector<std::string>& args);
int cmd_runs(const std::vector<std::string>& args);

}  // namespace alignd::daemon
