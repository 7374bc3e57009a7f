// One alignment run, on its own thread: snapshot, connect and check, initial samples, the
// Bayesian loop (routed batches, each sample measured only after verified arrival and journaled
// before anything else), then the final move (best point, readback-confirmed, or the snapshot).
// Faults: a disconnected PV holds the run in Fault until it returns (or, after the fault timeout,
// the run ends: motors STOPped, Stopped, the PV named in the message); a failed arrival makes that
// sample invalid, and too many stop the run. A resumed run replays its journal through tell().
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <spdlog/logger.h>

#include "daemon/journal/journal.h"
#include "daemon/service/control_pvs.h"
#include "daemon/service/problem_set.h"
#include "daemon/service/state_machine.h"
#include "epics/client.h"

namespace alignd::daemon {

class Instrument;

struct RunSettings {
    std::filesystem::path data;              // journal folder; reports go to runs/N/
    std::optional<std::int64_t> resume_run;  // continue this interrupted run from the journal
    int max_failed_moves = 3;                // failed arrivals before the run stops
    double fault_timeout_s = 600;            // seconds in Fault before the run ends; 0: wait forever
    bool return_on_stop = false;             // after Stop, move back to the snapshot
    bool write_report = true;
};

// The state machine is the service's; a run fires its transitions through this (thread-safe).
using FireFn = std::function<bool(Trigger, const std::string&)>;
using StateFn = std::function<State()>;

class Run {
public:
    Run(std::shared_ptr<const LoadedProblem> problem, Journal& journal, ControlPvs& pvs,
        const epics::Context& ca, std::shared_ptr<spdlog::logger> log, RunSettings settings, FireFn fire,
        StateFn state);
    ~Run();  // joins
    Run(const Run&) = delete;
    Run& operator=(const Run&) = delete;

    void start();
    // Thread-safe and quick: raises the stop flag and STOPs every motor now.
    void request_stop();
    // True when the run thread will not move anything any more (it may still be journaling).
    bool motors_idle() const;
    void set_paused(bool paused) { paused_ = paused; }
    bool paused() const { return paused_; }
    bool finished() const { return finished_; }
    std::int64_t id() const { return run_id_; }
    int evaluations() const { return evaluations_; }
    double best_fitness() const;
    const LoadedProblem& problem() const { return *problem_; }
    // The return of the final move, for those who wait for the run: "converged", "stopped", "failed".
    std::string outcome() const;

private:
    void body();
    void execute();
    struct Loop;

    std::shared_ptr<const LoadedProblem> problem_;
    Journal& journal_;
    ControlPvs& pvs_;
    const epics::Context& ca_;
    std::shared_ptr<spdlog::logger> log_;
    RunSettings settings_;
    FireFn fire_;
    StateFn state_;

    std::unique_ptr<Instrument> instrument_;
    std::atomic<bool> stop_{false}, paused_{false}, finished_{false}, moving_{false};
    std::atomic<std::int64_t> run_id_{0};
    std::atomic<int> evaluations_{0};
    mutable std::mutex m_;
    double best_fitness_ = 0;
    std::string outcome_ = "running";
    std::thread thread_;
};

}  // namespace alignd::daemon
