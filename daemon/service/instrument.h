// The beamline's hardware for one run, over Channel Access: a Motor per DOF (hard limits checked
// at every put, by the Motor and again here), the cameras with their image analyzers, and the
// scalar detectors. Connection state of every PV is watched, so that a disconnect is told apart
// from a failed move or a bad frame.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "config/beamline.h"
#include "core/error.h"
#include "core/imaging/analyzer.h"
#include "epics/camera.h"
#include "epics/client.h"
#include "epics/motor.h"
#include "epics/scalar_detector.h"

namespace alignd::daemon {

// A command that would leave a DOF's hard limits; nothing was put.
class LimitViolation : public Error {
public:
    using Error::Error;
};

struct Measurement {
    std::map<std::string, double> outputs;              // "cam.flux", "cam.sigma_x", ..., scalar names
    std::map<std::string, double> objectives;           // each objective's raw value (config::assess)
    std::vector<std::pair<std::string, double>> image;  // per camera: cx, cy, peak, saturated ...
    bool valid = true;
    std::string reason;
    // The first camera's frame as doubles, for the journal's PNG at start and best.
    std::vector<double> frame;
    int width = 0, height = 0;
};

class Instrument {
public:
    // Builds nothing yet: connect() does.
    Instrument(const epics::Context& ctx, const config::Beamline& beamline);
    ~Instrument();

    // Creates every motor, camera and detector; throws (naming the PV) when one cannot connect.
    void connect();
    bool connected_ok() const { return !motors_.empty() || beamline_.dofs.empty(); }
    // Name of a watched PV that is disconnected now, or empty.
    std::string disconnected_pv() const;

    std::vector<double> positions() const;  // readbacks, DOF order
    // Moves every DOF at once and verifies arrival; returns the readbacks. Throws LimitViolation
    // before any put when a target is outside the hard limits, epics::MotorError on a failed move.
    std::vector<double> move_to(const std::vector<double>& targets);
    // STOP to every motor (safe from any thread, also during move_to()).
    void stop_all();
    // Acquires every camera and scalar detector once and analyses the frames.
    Measurement measure(bool keep_frame);

private:
    const epics::Context& ctx_;
    const config::Beamline& beamline_;
    std::vector<std::unique_ptr<epics::Motor>> motors_;
    std::vector<std::unique_ptr<epics::Camera>> cameras_;
    std::vector<std::unique_ptr<epics::ScalarDetector>> scalars_;
    std::vector<std::unique_ptr<imaging::Analyzer>> analyzers_;
    // Watchers: one channel per motor readback and camera counter/array, for connection state.
    std::vector<std::unique_ptr<epics::Channel>> watch_;
    mutable std::mutex m_;
};

}  // namespace alignd::daemon
