// A child process owned by one object: started with an environment and a log file, SIGTERM'd
// (then SIGKILL'd) and reaped by the destructor. For `alignd demo` and the benchmark, which run
// the twin and the daemon as separate processes like on a beamline.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "daemon/process/child.h"

namespace alignd::daemon {

class ChildProcess : public process::Child {
public:
    ChildProcess(std::vector<std::string> argv, const std::map<std::string, std::string>& env,
                 const std::string& log_path);
    ~ChildProcess();  // terminate()

    // SIGTERM, wait up to `grace`, then SIGKILL; returns the exit status (128 + signal if killed).
    int terminate(std::chrono::milliseconds grace = std::chrono::milliseconds(5000)) {
        return Child::terminate(grace);
    }
    // Waits until the log holds `text` (true) or the child exits or the timeout passes (false).
    bool wait_for_log(const std::string& text, std::chrono::milliseconds timeout);
};

// A loopback port free for TCP and UDP a moment ago.
std::uint16_t free_loopback_port();
// The folder of the example configurations: the source tree's config/examples in a build, else
// where the package installs them (/usr/share/alignd).
std::string examples_dir();
// An executable next to this one (build tree: ../twin/<name> too), else on PATH.
std::string sibling_executable(const std::string& name);

}  // namespace alignd::daemon
