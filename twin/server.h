// The twin's Channel Access front end: serves a Beamline as motor records, an areaDetector-like
// camera with a Stats plugin, and fault-injection PVs under ${P}twin: (docs/twin.md lists them).
// A tick thread advances the simulated clock (wall time x time scale), posts what changed and
// completes put-callbacks when moves end and frames are ready.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "twin/beamline.h"

namespace alignd::twin {

struct ServeOptions {
    std::string prefix = "TWIN:";
    std::uint16_t port = 5064;  // UDP search and TCP
    double time_scale = 1.0;    // simulated seconds per wall second
    BeamlineOptions beamline;
};

class TwinServer {
public:
    // Binds and starts serving (throws epics::ServerError when the port is taken).
    explicit TwinServer(ServeOptions options);
    ~TwinServer();  // stops the tick thread and the server; pending put-callbacks are rejected
    TwinServer(const TwinServer&) = delete;
    TwinServer& operator=(const TwinServer&) = delete;

    std::uint16_t port() const;

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace alignd::twin
