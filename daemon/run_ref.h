// A run named on the command line: its number, or "last"; and the arguments every command about
// one journaled run takes (alignd export, alignd report): RUN [--data DIR] [--out PATH].
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/journal/journal.h"

namespace alignd::daemon {

std::int64_t resolve_run(const Journal& journal, const std::string& ref);

struct RunCommand {
    std::filesystem::path data;  // the data folder (--data, else the environment's, paths.h)
    std::unique_ptr<const Journal> journal;
    std::int64_t run = 0;
    std::optional<std::string> out;  // --out, when given
};

// Parses RUN [--data DIR] [--out PATH] and opens the data folder's journal. Prints
// "usage: alignd <command> RUN [--data DIR] [--out <out_name>]   (RUN: a number or 'last')" and
// returns nullopt when the arguments do not fit; throws JournalError when there is no journal and
// InvalidInput for an unknown option or RUN.
std::optional<RunCommand> parse_run_command(const std::vector<std::string>& argv, const std::string& command,
                                            const std::string& out_name);

}  // namespace alignd::daemon
