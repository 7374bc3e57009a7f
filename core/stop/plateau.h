// Stop when the best observed fitness improved by less than `tolerance` over the last `batches`
// optimization batches.
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include "core/stop/run_state.h"

namespace alignd::stop {

// batches <= 0 disables the rule. Needs `batches` optimization batches after the initial design.
inline std::optional<std::string> plateau(const RunState& s, int batches, double tolerance) {
    if (batches <= 0) return std::nullopt;
    const auto n = static_cast<int>(s.best_after_batch.size());
    if (n < batches + 1) return std::nullopt;
    const double gain = s.best_after_batch[n - 1] - s.best_after_batch[n - 1 - batches];
    if (gain < tolerance) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "plateau: best fitness improved by %.3g (< %.3g) over %d batches",
                      gain, tolerance, batches);
        return std::string(buf);
    }
    return std::nullopt;
}

}  // namespace alignd::stop
