// The alignment problems a daemon serves: one per configuration file (--config FILE, repeated, or
// a folder of *.yaml), each kept with its exact text so a run journals what it ran. Reloaded as a
// whole on SIGHUP: every file is validated before the new set replaces the old.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "config/beamline.h"
#include "daemon/journal/journal.h"

namespace alignd::daemon {

struct LoadedProblem {
    std::string name;  // the file's stem: the Config PV's choice
    std::string path;
    std::string text;  // byte for byte
    // What a run journals: this file and every include: it was built from, as parsed, and
    // config_hash() over them.
    std::vector<ConfigFile> files;
    std::string hash;
    config::Beamline beamline;
};

using ProblemSet = std::vector<std::shared_ptr<const LoadedProblem>>;

// Expands folders (their *.yaml files, sorted) and loads every file; throws config::ConfigError
// (every problem of the first bad file) or Error when nothing is given or prefixes differ.
ProblemSet load_problems(const std::vector<std::string>& paths,
                         const std::map<std::string, std::string>& macros);

}  // namespace alignd::daemon
