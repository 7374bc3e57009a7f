// `alignd analyze FILE [--option value ...]`: the image analysis of a saved frame as one JSON object.
#pragma once

#include <string>
#include <vector>

#include "core/imaging/analyzer.h"

namespace alignd::daemon {

int cmd_analyze(const std::vector<std::string>& args);

// The JSON object `alignd analyze` prints (one line): every output and every label.
std::string beam_stats_json(const imaging::BeamStats& stats);

}  // namespace alignd::daemon
