// Stop when the wall-clock budget is spent.
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include "core/stop/run_state.h"

namespace alignd::stop {

// budget_s <= 0 disables the rule.
inline std::optional<std::string> wall_clock(const RunState& s, double budget_s) {
    if (budget_s > 0.0 && s.elapsed_s >= budget_s) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "wall-clock budget spent (%.1f s of %.1f s)", s.elapsed_s, budget_s);
        return std::string(buf);
    }
    return std::nullopt;
}

}  // namespace alignd::stop
