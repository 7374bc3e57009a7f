// The whole simulated beamline: a variant's motors, the optics behind them, the camera, and the
// faults tests inject. Pure C++ on a simulated clock (seconds, passed in); the CA front end
// (twin/server.h) drives it from wall time times the time scale. Not thread-safe: one owner.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "twin/camera.h"
#include "twin/motor.h"
#include "twin/optics.h"
#include "twin/variant.h"

namespace alignd::twin {

struct BeamlineOptions {
    std::string variant = "kb4";
    std::uint64_t seed = 1;  // photon and read noise, hot pixel positions
    CameraConfig camera;
    // Initial motor positions (EGU); empty: every motor at 0, so the KB mirrors start at their
    // fiducial misalignment from the optimum.
    std::vector<double> start;
};

class Beamline {
public:
    explicit Beamline(BeamlineOptions options);

    const Variant& variant() const { return variant_; }
    const Optics& optics() const { return optics_; }
    const CameraModel& camera() const { return camera_; }
    std::size_t dim() const { return motors_.size(); }
    SimMotor& motor(std::size_t i) { return motors_.at(i); }
    const SimMotor& motor(std::size_t i) const { return motors_.at(i); }

    // Brings every motor to simulated time t.
    void advance(double t);
    // Where the optics are (each motor's element position, after its play).
    std::vector<double> element_positions() const;
    Beam beam(bool keep_rays = false) const;
    double fitness() const;  // noise-free log power density at the element positions

    // One exposure of `acquire_time` simulated seconds with the current optics and faults.
    Frame acquire(double acquire_time);

    void set_camera_fault(FrameFault f) { camera_fault_ = f; }
    FrameFault camera_fault() const { return camera_fault_; }
    // The next n frames see no beam (a beam dump), then the beam returns.
    void dump_beam(int frames) { dump_frames_ = frames < 0 ? 0 : frames; }
    int dumped_frames_left() const { return dump_frames_; }

private:
    Variant variant_;
    Optics optics_;
    CameraModel camera_;
    std::vector<SimMotor> motors_;
    std::mt19937_64 rng_;
    FrameFault camera_fault_ = FrameFault::none;
    int dump_frames_ = 0;
};

}  // namespace alignd::twin
