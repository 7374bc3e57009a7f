// The twin's sample camera: renders the traced beam into a 12- or 16-bit frame with photon
// (Poisson) noise, Gaussian read noise, a background pedestal with a gradient, a few hot pixels
// and saturation at full scale. The camera images the sample plane; the beam can miss it.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "twin/optics.h"

namespace alignd::twin {

struct CameraConfig {
    int width = 640, height = 480;
    int bits = 16;           // 12 or 16
    double fov_width = 0.8;  // mm of the sample plane across the frame; square pixels
    int hot_pixels = 6;
    std::uint64_t seed = 1;  // places the hot pixels
};

struct Frame {
    int width = 0, height = 0, bits = 16;
    std::vector<std::uint16_t> pixels;  // row-major, row index grows with y, column with x
    std::uint16_t at(int col, int row) const { return pixels[static_cast<std::size_t>(row) * width + col]; }
};

enum class FrameFault {
    none,
    empty,      // every pixel 0 (a dead readout)
    saturated,  // every pixel at full scale
    no_beam,    // background, noise and hot pixels only (a beam dump)
};

// NDPluginStats-like scalars of a frame, in pixels and ADU. Centroid and sigma weigh each pixel by
// max(0, value - threshold); SigmaXY is the correlation coefficient of the two projections.
// Pixels listed in `masked` (the camera's known hot pixels, as a Process plugin's defect map
// would remove them) count in neither.
struct FrameStats {
    double total = 0, max_value = 0, centroid_x = 0, centroid_y = 0, sigma_x = 0, sigma_y = 0, sigma_xy = 0;
};
FrameStats frame_stats(const Frame& frame, double threshold, const std::vector<std::size_t>& masked = {});

class CameraModel {
public:
    explicit CameraModel(CameraConfig config);

    const CameraConfig& config() const { return config_; }
    std::uint16_t full_scale() const { return static_cast<std::uint16_t>((1u << config_.bits) - 1u); }
    double pixel_size() const { return config_.fov_width / config_.width; }  // mm
    // ADU per photon: scales with the full scale and with the pixel area, so that the beam's peak
    // at the optimum sits near 45 % of full scale for every frame size and depth (AcquireTime 0.05 s).
    double gain() const;
    double read_noise() const;  // ADU rms
    // Pixel coordinates (column, row; centres at integers) of a sample-plane point in mm.
    double column_of(double x) const { return x / pixel_size() + 0.5 * config_.width - 0.5; }
    double row_of(double y) const { return y / pixel_size() + 0.5 * config_.height - 0.5; }
    double pedestal(int col, int row) const;  // ADU, without noise
    // A threshold that the background never reaches: the highest pedestal plus 8 read-noise sigma.
    double background_threshold() const;
    const std::vector<std::size_t>& hot_pixel_indices() const { return hot_; }

    // Expected photons per pixel of the beam (blurred by the design PSF, integrated per pixel).
    std::vector<double> expected_photons(const Beam& beam, const BeamlineDesign& design,
                                         double acquire_time) const;
    Frame acquire(const Beam& beam, const BeamlineDesign& design, double acquire_time, std::mt19937_64& rng,
                  FrameFault fault = FrameFault::none) const;

private:
    CameraConfig config_;
    std::vector<std::size_t> hot_;
    std::vector<double> hot_level_;
};

}  // namespace alignd::twin
