// A run named on the command line: its number, or "last".
#pragma once

#include <cstdint>
#include <string>

#include "daemon/journal/journal.h"

namespace alignd::daemon {

std::int64_t resolve_run(const Journal& journal, const std::string& ref);

}  // namespace alignd::daemon
