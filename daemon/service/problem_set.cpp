#include "daemon/service/problem_set.h"

#include <algorithm>
#include <filesystem>

namespace alignd::daemon {

ProblemSet load_problems(const std::vector<std::string>& paths,
                         const std::map<std::string, std::string>& macros) {
    std::vector<std::string> files;
    for (const auto& p : paths) {
        if (std::filesystem::is_directory(p)) {
            std::vector<std::string> found;
            for (const auto& e : std::filesystem::directory_iterator(p))
                if (e.is_regular_file() &&
                    (e.path().extension() == ".yaml" || e.path().extension() == ".yml"))
                    found.push_back(e.path().string());
            std::sort(found.begin(), found.end());
            if (found.empty()) throw Error("config folder " + p + " holds no .yaml file");
            files.insert(files.end(), found.begin(), found.end());
        } else {
            files.push_back(p);
        }
    }
    if (files.empty()) throw InvalidInput("no configuration given: use --config FILE or --config FOLDER");
    config::LoadOptions options = config::LoadOptions::from_env();
    options.mode = config::LoadOptions::Mode::daemon;
    for (const auto& [k, v] : macros) options.macros[k] = v;
    ProblemSet out;
    for (const auto& f : files) {
        auto p = std::make_shared<LoadedProblem>();
        p->path = std::filesystem::absolute(f).string();
        p->name = std::filesystem::path(f).stem().string();
        p->beamline = config::load_file(f, options);
        // The text journaled is the text parsed (read once, by the loader).
        p->text = p->beamline.sources.front().text;
        for (const auto& s : p->beamline.sources) p->files.push_back({s.path, s.text});
        p->hash = config_hash(p->files);
        for (const auto& q : out)
            if (q->name == p->name)
                throw Error("two configurations are named " + p->name + ": " + q->path + " and " + p->path);
        if (!out.empty() && out.front()->beamline.prefix != p->beamline.prefix)
            throw Error("configurations of one daemon share one prefix: " + out.front()->path + " has '" +
                        out.front()->beamline.prefix + "', " + p->path + " has '" + p->beamline.prefix + "'");
        out.push_back(std::move(p));
    }
    return out;
}

}  // namespace alignd::daemon
