// Camera: an areaDetector detector over Channel Access (cam1: driver, image1: NDStdArrays).
//
// A frame is triggered by a put-callback on cam1:Acquire (current ADCore completes it when the
// acquisition is done) or, for a free-running camera, by waiting until cam1:ArrayCounter_RBV has
// advanced past the moment of the call; then image1:ArrayData is read at the current
// ArraySize0_RBV x ArraySize1_RBV and DataType_RBV. Frames can be averaged and a dark frame kept
// and subtracted. The result is consumable by core imaging through Frame::view().
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/imaging/image.h"
#include "epics/client.h"

namespace alignd::epics {

class CameraError : public Error {
public:
    using Error::Error;
};

enum class Trigger {
    Acquire,  // put-callback cam1:Acquire = 1 and wait for it (ImageMode Single)
    Counter,  // free-running: wait for ArrayCounter_RBV to advance by `skip_frames` + 1
};

struct CameraConfig {
    std::string name = "camera";  // for messages
    std::string prefix;           // areaDetector $(P), e.g. "TWIN:"
    std::string cam = "cam1:";    // driver $(R)
    std::string image = "image1:";
    Trigger trigger = Trigger::Acquire;
    // Counter mode: frames to let pass before the one returned, so that its exposure started after
    // the call (1 by default: the frame in progress at the call may straddle a move).
    int skip_frames = 1;
    // Acquire mode: put cam1:ImageMode = Single (0) at connect, since in areaDetector's default
    // Continuous mode the Acquire put-callback completes only when acquisition is stopped.
    bool single_mode = true;
    double timeout = 10.0;  // seconds per frame (trigger + readout)
    double connect_timeout = 5.0;
    // Optional shutter for dark frames: this PV is put to `shutter_closed` during capture_dark()
    // and back to `shutter_open` afterwards.
    std::string shutter;
    double shutter_closed = 1;
    double shutter_open = 0;
};

// One frame: owns its pixels; view() lends them to core imaging.
struct Frame {
    int width = 0;
    int height = 0;
    imaging::PixelType type = imaging::PixelType::u16;
    std::vector<std::uint8_t> bytes;  // width * height samples of `type`, x fastest
    std::int64_t counter = -1;        // ArrayCounter_RBV after the frame (last frame of an average)
    int averaged = 1;                 // frames in this one (averages are f64)
    std::chrono::system_clock::time_point stamp{};

    imaging::ImageView view() const { return imaging::ImageView{bytes.data(), type, width, height}; }
    std::size_t pixels() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
    // Pixel i as a double, whatever the type.
    double at(std::size_t i) const;
};

class Camera {
public:
    Camera(const Context& ctx, CameraConfig config);
    ~Camera();
    Camera(Camera&&) noexcept;
    Camera& operator=(Camera&&) noexcept;

    const CameraConfig& config() const;

    // Triggers (or waits for) one frame and reads it. With n > 1, the mean of n frames (f64).
    // With a dark frame captured and `subtract_dark`, the result is frame - dark (f64).
    Frame acquire(int n = 1, bool subtract_dark = false);
    // Reads whatever frame image1:ArrayData holds now, without triggering.
    Frame read() const;
    // The mean of n frames with the shutter closed (when configured), kept for subtraction.
    const Frame& capture_dark(int n = 1);
    const std::optional<Frame>& dark() const;
    std::int64_t counter() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The pixel-wise mean of frames of one size (f64).
Frame average(const std::vector<Frame>& frames);
// a - b pixel-wise (f64); sizes must match.
Frame subtract(const Frame& a, const Frame& b);

}  // namespace alignd::epics
