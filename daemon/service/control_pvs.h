// The daemon's control and status PVs (daemon/service/pv_layout.h), served by the project's CA
// server. Writes to Start/Stop/Pause/Resume/Config become Commands in a queue the service loop
// drains; writes are accepted only from the configured hosts (the server enforces it, per PV).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "daemon/service/pv_layout.h"
#include "daemon/service/state_machine.h"
#include "epics/server.h"

namespace alignd::daemon {

struct Command {
    enum class Kind { Start, Stop, Pause, Resume, SelectConfig, Reload, Terminate } kind;
    int config = -1;     // SelectConfig
    std::string origin;  // "host (user)" or "signal"
};

// Thread-safe queue between CA put handlers (or signal handling) and the service loop.
class CommandQueue {
public:
    void push(Command c);
    // Waits up to `timeout` for a command.
    std::optional<Command> pop(std::chrono::milliseconds timeout);

private:
    std::mutex m_;
    std::condition_variable cv_;
    std::deque<Command> q_;
};

// What the status PVs show; posted as a whole or field by field.
class ControlPvs {
public:
    // Serves the fixed PVs under `prefix` plus the per-DOF/objective PVs of `layout`, and the
    // Config enum of `problems`. Throws epics::ServerError when a name is taken.
    ControlPvs(epics::Server& server, const std::string& prefix, const std::vector<std::string>& write_hosts,
               CommandQueue& commands, int history);

    const std::string& prefix() const { return prefix_; }
    // Adds (never removes) per-DOF and per-objective PVs; sets the DOF arrays' names.
    void ensure_layout(const PvLayout& layout);
    void set_problems(const std::vector<std::string>& names, int selected);
    void select_problem(int index, const std::vector<std::string>& dofs);

    void post_state(State s);
    void post_message(const std::string& message);
    void post_run(std::int64_t run);
    void post_progress(int evaluations, int iteration, double eta_seconds);
    // After each sample: the fitness (NaN when invalid), the best so far, readbacks, best point
    // and the objectives' raw values.
    void post_sample(double fitness, double best_fitness, const std::vector<std::string>& dofs,
                     const std::vector<double>& current, const std::vector<double>& best,
                     const std::map<std::string, double>& objectives);
    void reset_history();
    void post_paused(bool paused);
    void beat();

    // Every PV name served, for `alignd pvs` and tests.
    std::vector<std::string> names() const;

private:
    epics::SharedPV& pv(const std::string& relative);
    void add(const std::string& relative, epics::SharedPV pv);

    epics::Server& server_;
    std::string prefix_;
    epics::Access write_access_;
    CommandQueue& commands_;
    std::size_t history_;
    std::map<std::string, epics::SharedPV> pvs_;  // by name relative to the prefix
    std::vector<double> fitness_history_, best_history_;
    std::int32_t heartbeat_ = 0;
    std::mutex m_;  // history and heartbeat
};

}  // namespace alignd::daemon
