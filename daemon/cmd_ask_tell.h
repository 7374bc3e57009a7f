// `alignd ask-tell --config CONFIG`: the agent without EPICS, for external drivers (a Bluesky
// plan, a script, a benchmark), speaking JSON lines on stdin and stdout (docs/config.md).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "config/beamline.h"

namespace alignd::daemon {

// One conversation: each request line gets exactly one answer line. A bad line gets
// {"error": "..."} and the session goes on.
//   {"ask": q}                                   -> {"points": [{"dof": value, ...}, ...]}
//   {"tell": [{"x": {...}, "y": {...}, "valid": true, "reason": "..."}]}  -> {"ok": n}
//   {"best": true}                               -> {"x": {...}, "fitness": f, "posterior_mean": m, "index":
//   i}
//   {"state": true}                              -> {"evaluations": n, "batches": b, "converged": c, ...}
class AskTellSession {
public:
    explicit AskTellSession(config::Beamline beamline);
    ~AskTellSession();
    AskTellSession(const AskTellSession&) = delete;
    AskTellSession& operator=(const AskTellSession&) = delete;

    // The answer to one request line (without the newline).
    std::string handle(const std::string& line);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// alignd ask-tell --config CONFIG [-m NAME=VALUE]...: serves stdin until end of file.
int cmd_ask_tell(const std::vector<std::string>& args);

}  // namespace alignd::daemon
