// A child process owned by one object: started from argv with this process's environment plus
// overrides, stdout and stderr to a log file, signalled, waited for, and killed and reaped by the
// destructor if it still runs. Shared by `alignd demo`, the benchmark and the tests' Subprocess
// (its own small library, alignd_process, so the tests need not link the daemon).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace alignd::process {

struct SpawnOptions {
    std::map<std::string, std::string> env;  // overrides of this process's environment
    std::string log_path;                    // stdout and stderr (truncated); empty: inherited
    bool new_process_group = false;          // the child leads its own process group
};

class Child {
public:
    // Starts argv[0] (a path; no PATH search). The child starts with no signal blocked and stdin
    // from /dev/null. Throws alignd::Error for an empty argv or a failed fork.
    Child(std::vector<std::string> argv, SpawnOptions options);
    ~Child();  // SIGKILL and reap when still running
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;

    pid_t pid() const { return pid_; }
    bool running();
    void signal(int sig);  // nothing once it has exited
    // Waits for exit; returns the exit status (128 + signal when killed), or -1 on timeout.
    int wait(std::chrono::milliseconds timeout);
    // SIGTERM, wait up to `grace`, then SIGKILL; returns the exit status.
    int terminate(std::chrono::milliseconds grace);
    const std::string& log_path() const { return log_path_; }
    std::string log() const;  // the log file's contents (empty without one)

private:
    pid_t pid_ = -1;
    int status_ = -1;
    std::string log_path_;
};

}  // namespace alignd::process
