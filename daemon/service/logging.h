// The daemon's logger: one line per event, for operators. Under systemd (JOURNAL_STREAM or
// INVOCATION_ID set) the time is left out of the console pattern, because journald stamps every
// line itself, and each line starts with a syslog priority prefix ("<6>") that journald parses.
#pragma once

#include <memory>
#include <string>

#include <spdlog/logger.h>

namespace alignd::daemon {

struct LogOptions {
    std::string level = "info";  // trace, debug, info, warn, error
    std::string file;            // also log here (with times), when not empty
    bool systemd = false;        // see under_systemd()
};

// True when the process's stderr is journald's (systemd sets JOURNAL_STREAM and INVOCATION_ID).
bool under_systemd();
// The console pattern for the two cases.
std::string console_pattern(bool systemd);
std::shared_ptr<spdlog::logger> make_logger(const LogOptions& options, const std::string& name = "alignd");

}  // namespace alignd::daemon
