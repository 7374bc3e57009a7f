#include "daemon/service/pv_layout.h"

namespace alignd::daemon {

std::vector<PvSpec> control_pvs(const PvLayout& l) {
    const std::string& p = l.prefix;
    std::vector<PvSpec> out{
        {p + "Start", PvKind::Command, true, "", "write 1: start a run of the selected Config"},
        {p + "Stop", PvKind::Command, true, "", "write 1: STOP every motor and end the run"},
        {p + "Pause", PvKind::Command, true, "", "write 1: hold before the next move"},
        {p + "Resume", PvKind::Command, true, "", "write 1: continue after Pause"},
        {p + "State", PvKind::Enum, false, "",
         "Idle Connecting Sampling Optimizing MovingToBest Converged Stopping Stopped Fault"},
        {p + "Message", PvKind::String, false, "", "the last event, for operators (40 characters)"},
        {p + "LongMessage", PvKind::CharArray, false, "", "the last event, in full"},
        {p + "Config", PvKind::Enum, true, "", "which loaded problem Start runs"},
        {p + "ConfigName", PvKind::String, false, "", "the selected problem's name"},
        {p + "Run", PvKind::Long, false, "", "journal number of the current or last run"},
        {p + "Evaluations", PvKind::Long, false, "", "samples measured in this run"},
        {p + "Iteration", PvKind::Long, false, "", "batches asked of the agent in this run"},
        {p + "Fitness", PvKind::Double, false, "", "fitness of the last valid sample"},
        {p + "BestFitness", PvKind::Double, false, "", "best fitness so far"},
        {p + "FitnessHistory", PvKind::DoubleArray, false, "", "fitness per evaluation (NaN when invalid)"},
        {p + "BestFitnessHistory", PvKind::DoubleArray, false, "", "best fitness so far per evaluation"},
        {p + "DofNames", PvKind::StringArray, false, "", "the DOFs of the selected problem"},
        {p + "DofCurrent", PvKind::DoubleArray, false, "", "each DOF's last readback"},
        {p + "DofBest", PvKind::DoubleArray, false, "", "each DOF at the best point"},
        {p + "ETA", PvKind::Double, false, "s", "estimated seconds to the end of the run"},
        {p + "Heartbeat", PvKind::Long, false, "", "counts up once a second while the daemon lives"},
        {p + "Paused", PvKind::Long, false, "", "1 while paused by the operator"},
    };
    for (std::size_t i = 0; i < l.dofs.size(); ++i) {
        const std::string u = i < l.dof_units.size() ? l.dof_units[i] : "";
        out.push_back({p + l.dofs[i] + ":Current", PvKind::Double, false, u, l.dofs[i] + " readback"});
        out.push_back({p + l.dofs[i] + ":Best", PvKind::Double, false, u, l.dofs[i] + " at the best point"});
    }
    for (const auto& o : l.objectives)
        out.push_back({p + o + ":Last", PvKind::Double, false, "", o + " at the last sample"});
    return out;
}

}  // namespace alignd::daemon
