// Test support: a child process owned by one object (killed and reaped in the destructor).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace alignd::test {

class Subprocess {
public:
    // Starts argv[0] (a path) with argv, the current environment plus `env` overrides.
    // stdout and stderr go to `log_path` when given, else are inherited.
    Subprocess(std::vector<std::string> argv, std::map<std::string, std::string> env = {},
               std::string log_path = {});
    ~Subprocess();
    Subprocess(const Subprocess&) = delete;
    Subprocess& operator=(const Subprocess&) = delete;

    pid_t pid() const { return pid_; }
    bool running();
    void signal(int sig);
    // Waits for exit; returns the exit status (128 + signal when killed), or -1 on timeout.
    int wait(std::chrono::milliseconds timeout);
    // SIGTERM, then SIGKILL after `grace`.
    int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
    const std::string& log_path() const { return log_path_; }
    std::string log() const;  // contents of the log file, if any

private:
    pid_t pid_ = -1;
    int status_ = -1;
    std::string log_path_;
};

// Path of a built executable, e.g. binary("daemon/alignd").
std::string binary(const std::string& relative);
// Path under the source tree, e.g. source("config/examples/twin-kb4.yaml").
std::string source(const std::string& relative);
// A fresh empty directory under the build tree's test scratch area.
std::string scratch_dir(const std::string& name);

}  // namespace alignd::test
