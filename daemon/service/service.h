// The daemon: serves the control and status PVs, owns the state machine, starts one Run at a
// time when Start is written, and handles signals (SIGTERM/SIGINT: clean stop and exit; SIGHUP:
// reload the configurations, validated first), systemd notification and the heartbeat.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/logger.h>

namespace alignd::daemon {

struct ServiceOptions {
    std::vector<std::string> configs;  // files or folders
    std::map<std::string, std::string> macros;
    std::filesystem::path data;         // journal folder (created)
    std::optional<std::uint16_t> port;  // the CA server's port; default from EPICS_CAS_SERVER_PORT
    bool resume = true;                 // continue an interrupted run found in the journal
    int max_failed_moves = 3;
    double fault_timeout_s = 600;  // a run in Fault longer than this ends (0: waits forever)
    bool return_on_stop = false;
    bool start_at_launch = false;  // behave as if Start had been written once (tests, demo)
};

// Runs until SIGTERM or SIGINT; returns the exit status. Signals must be blocked in every thread
// (block_service_signals()) before anything starts a thread.
int run_service(const ServiceOptions& options, std::shared_ptr<spdlog::logger> log);
void block_service_signals();

}  // namespace alignd::daemon
