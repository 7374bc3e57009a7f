// The daemon's own control and status PVs, by name, under the beamline's prefix. The one list
// that the CA service (control_pvs.cpp), the panels (daemon/panel) and `alignd pvs` share.
#pragma once

#include <string>
#include <vector>

namespace alignd::daemon {

struct PvLayout {
    std::string prefix;  // e.g. "BL:ALIGN:"
    std::vector<std::string> dofs, dof_units, objectives;
    int history = 2000;  // length of the history arrays
};

enum class PvKind { Command, Enum, String, Long, Double, DoubleArray, StringArray, CharArray };

struct PvSpec {
    std::string name;  // full name
    PvKind kind;
    bool writable;  // from the configured hosts only
    std::string units;
    std::string description;
};

// Fixed names (relative to the prefix):
//   Start Stop Pause Resume (write 1)   State (enum)  Message (string)  LongMessage (char array)
//   Config (enum, writable)  ConfigName  Run  Evaluations  Iteration  Fitness  BestFitness
//   FitnessHistory BestFitnessHistory (double arrays)  DofNames DofCurrent DofBest (arrays)
//   ETA (s)  Heartbeat  Paused
// Per DOF:        <dof>:Current <dof>:Best   (EGU)
// Per objective:  <objective>:Last           (raw output)
std::vector<PvSpec> control_pvs(const PvLayout& layout);

}  // namespace alignd::daemon
