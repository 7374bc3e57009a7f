// `alignd check CONFIG`: validate a beamline file, then connect every PV it names and report.
#pragma once

#include <string>
#include <vector>

namespace alignd::daemon {

// alignd check CONFIG [-m NAME=VALUE]... [--timeout SECONDS] [--no-connect]
// Exit status 0 when the file is valid and every PV connected without a mismatch, 1 otherwise,
// 2 for a usage error.
int cmd_check(const std::vector<std::string>& args);

}  // namespace alignd::daemon
