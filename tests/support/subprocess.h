// Test support: a child process owned by one object (killed and reaped in the destructor), and
// paths in the source and build trees.
#pragma once

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "daemon/process/child.h"

namespace alignd::test {

// alignd::process::Child (daemon/process/child.h) leading its own process group.
class Subprocess : public process::Child {
public:
    // Starts argv[0] (a path) with argv, the current environment plus `env` overrides.
    // stdout and stderr go to `log_path` when given, else are inherited.
    Subprocess(std::vector<std::string> argv, std::map<std::string, std::string> env = {},
               std::string log_path = {})
        : Child(std::move(argv), {std::move(env), std::move(log_path), true}) {}

    // SIGTERM, then SIGKILL after `grace`; the exit status.
    int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000)) { return terminate(grace); }
};

// Path of a built executable, e.g. binary("daemon/alignd").
std::string binary(const std::string& relative);
// Path under the source tree, e.g. source("config/examples/twin-kb4.yaml").
std::string source(const std::string& relative);
// The whole file (empty when it cannot be read).
std::string read_file(const std::string& path);
// A fresh empty directory under the build tree's test scratch area.
std::string scratch_dir(const std::string& name);

}  // namespace alignd::test
