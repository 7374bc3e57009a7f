// Stop when the evaluation budget is spent.
#pragma once

#include <optional>
#include <string>

#include "core/stop/run_state.h"

namespace alignd::stop {

// max <= 0 disables the rule.
inline std::optional<std::string> max_evaluations(const RunState& s, int max) {
    if (max > 0 && s.evaluations >= max)
        return "evaluation budget spent (" + std::to_string(s.evaluations) + " of " + std::to_string(max) +
               ")";
    return std::nullopt;
}

}  // namespace alignd::stop
