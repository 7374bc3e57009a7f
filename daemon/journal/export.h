// A run out of the journal as CSV (one row per sample) and JSON (the run, its samples, refits and
// events), for analysis elsewhere.
#pragma once

#include <cstdint>
#include <string>

#include "daemon/journal/journal.h"

namespace alignd::daemon {

// Columns: seq, batch, phase, valid, reason, fitness, t_requested, t_arrived, t_measured, then
// setpoint:<dof>, readback:<dof> per DOF, output:<name> and image:<name> per quantity seen.
std::string export_csv(const Journal& journal, std::int64_t run_id);
std::string export_json(const Journal& journal, std::int64_t run_id);

}  // namespace alignd::daemon
