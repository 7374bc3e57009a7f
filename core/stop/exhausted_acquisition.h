// Stop when the acquisition is exhausted: the largest expected improvement of the proposed points
// stayed below `fraction` of the fitness noise standard deviation for `batches` asks in a row
// (nothing left that the models expect to beat the noise).
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include "core/stop/run_state.h"

namespace alignd::stop {

// batches <= 0 disables the rule.
inline std::optional<std::string> exhausted_acquisition(const RunState& s, int batches, double fraction) {
    if (batches <= 0) return std::nullopt;
    const auto n = static_cast<int>(s.ei_over_noise.size());
    if (n < batches) return std::nullopt;
    for (int i = n - batches; i < n; ++i)
        if (!(s.ei_over_noise[i] < fraction)) return std::nullopt;
    char buf[128];
    std::snprintf(buf, sizeof buf,
                  "acquisition exhausted: max EI below %.3g noise standard deviations for %d asks", fraction,
                  batches);
    return std::string(buf);
}

}  // namespace alignd::stop
