#include "twin/camera.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace alignd::twin {

namespace {
constexpr double kReferencePixel = 0.8 / 640.0;  // mm
constexpr double kGain16 = 2.0;                  // ADU/photon for 16 bits at the reference pixel
}  // namespace

CameraModel::CameraModel(CameraConfig config) : config_(config) {
    if (config_.bits != 12 && config_.bits != 16) throw InvalidInput("twin camera: bits must be 12 or 16");
    if (config_.width < 8 || config_.height < 8 || config_.width > 8192 || config_.height > 8192)
        throw InvalidInput("twin camera: frame size must be between 8x8 and 8192x8192");
    std::mt19937_64 rng(config_.seed * 0x9E3779B97F4A7C15ull + 7);
    const std::size_t n = static_cast<std::size_t>(config_.width) * config_.height;
    std::uniform_int_distribution<std::size_t> where(0, n - 1);
    std::uniform_real_distribution<double> level(0.5, 1.0);
    for (int i = 0; i < config_.hot_pixels; ++i) {
        hot_.push_back(where(rng));
        hot_level_.push_back(level(rng) * full_scale());
    }
}

double CameraModel::gain() const {
    const double depth = (full_scale() + 1.0) / 65536.0;
    const double area = (kReferencePixel / pixel_size()) * (kReferencePixel / pixel_size());
    return kGain16 * depth * area;
}

double CameraModel::read_noise() const {
    return 40.0 * (full_scale() + 1.0) / 65536.0;
}

double CameraModel::pedestal(int col, int row) const {
    // 1600 ADU (16-bit) rising by 800 across and 400 down the frame: stray light and dark current.
    const double scale = (full_scale() + 1.0) / 65536.0;
    return scale * (1600.0 + 800.0 * col / (config_.width - 1.0) + 400.0 * row / (config_.height - 1.0));
}

double CameraModel::background_threshold() const {
    return pedestal(config_.width - 1, config_.height - 1) + 8.0 * read_noise();
}

std::vector<double> CameraModel::expected_photons(const Beam& beam, const BeamlineDesign& design,
                                                  double acquire_time) const {
    const int w = config_.width, h = config_.height;
    std::vector<double> img(static_cast<std::size_t>(w) * h, 0.0);
    const double photons_per_ray = beam.ray_weight * acquire_time;
    // Pixel integration: each ray lands in one pixel; the PSF then blurs the binned image.
    const double px = pixel_size();
    const double x0 = -0.5 * w * px, y0 = -0.5 * h * px;
    for (const auto& r : beam.rays) {
        const double c = std::floor((r[0] - x0) / px), q = std::floor((r[1] - y0) / px);
        if (c < 0 || q < 0 || c >= w || q >= h) continue;
        img[static_cast<std::size_t>(q) * w + static_cast<std::size_t>(c)] += photons_per_ray;
    }
    const double s = design.psf_sigma / px;
    if (s < 0.05) return img;
    const int radius = static_cast<int>(std::ceil(4.0 * s));
    std::vector<double> k(2 * radius + 1);
    double norm = 0;
    for (int i = -radius; i <= radius; ++i) norm += k[i + radius] = std::exp(-0.5 * i * i / (s * s));
    for (auto& v : k) v /= norm;
    std::vector<double> tmp(img.size(), 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v = img[static_cast<std::size_t>(y) * w + x];
            if (v == 0.0) continue;
            for (int i = -radius; i <= radius; ++i) {
                const int xx = x + i;
                if (xx >= 0 && xx < w) tmp[static_cast<std::size_t>(y) * w + xx] += v * k[i + radius];
            }
        }
    std::fill(img.begin(), img.end(), 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v = tmp[static_cast<std::size_t>(y) * w + x];
            if (v == 0.0) continue;
            for (int i = -radius; i <= radius; ++i) {
                const int yy = y + i;
                if (yy >= 0 && yy < h) img[static_cast<std::size_t>(yy) * w + x] += v * k[i + radius];
            }
        }
    return img;
}

Frame CameraModel::acquire(const Beam& beam, const BeamlineDesign& design, double acquire_time,
                           std::mt19937_64& rng, FrameFault fault) const {
    Frame f;
    f.width = config_.width;
    f.height = config_.height;
    f.bits = config_.bits;
    const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
    const double full = full_scale();
    if (fault == FrameFault::empty || fault == FrameFault::saturated) {
        f.pixels.assign(n, fault == FrameFault::empty ? 0 : full_scale());
        return f;
    }
    std::vector<double> photons;
    if (fault != FrameFault::no_beam) photons = expected_photons(beam, design, acquire_time);
    f.pixels.resize(n);
    std::normal_distribution<double> read(0.0, read_noise());
    const double g = gain();
    for (int row = 0; row < f.height; ++row)
        for (int col = 0; col < f.width; ++col) {
            const std::size_t i = static_cast<std::size_t>(row) * f.width + col;
            double adu = pedestal(col, row) + read(rng);
            if (!photons.empty() && photons[i] > 0.0) {
                std::poisson_distribution<long> shot(photons[i]);
                adu += g * static_cast<double>(shot(rng));
            }
            f.pixels[i] = static_cast<std::uint16_t>(std::clamp(std::round(adu), 0.0, full));
        }
    for (std::size_t j = 0; j < hot_.size(); ++j)
        f.pixels[hot_[j]] =
            static_cast<std::uint16_t>(std::clamp(f.pixels[hot_[j]] + hot_level_[j], 0.0, full));
    return f;
}

FrameStats frame_stats(const Frame& f, double threshold, const std::vector<std::size_t>& masked) {
    FrameStats s;
    std::vector<bool> skip(f.pixels.size(), false);
    for (auto i : masked)
        if (i < skip.size()) skip[i] = true;
    double w = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (int row = 0; row < f.height; ++row)
        for (int col = 0; col < f.width; ++col) {
            if (skip[static_cast<std::size_t>(row) * f.width + col]) continue;
            const double v = f.at(col, row);
            s.total += v;
            s.max_value = std::max(s.max_value, v);
            const double q = v - threshold;
            if (q <= 0) continue;
            w += q;
            sx += q * col;
            sy += q * row;
            sxx += q * col * col;
            syy += q * row * row;
            sxy += q * col * row;
        }
    if (w > 0) {
        s.centroid_x = sx / w;
        s.centroid_y = sy / w;
        const double vx = std::max(0.0, sxx / w - s.centroid_x * s.centroid_x);
        const double vy = std::max(0.0, syy / w - s.centroid_y * s.centroid_y);
        s.sigma_x = std::sqrt(vx);
        s.sigma_y = std::sqrt(vy);
        const double cxy = sxy / w - s.centroid_x * s.centroid_y;
        s.sigma_xy = vx > 0 && vy > 0 ? cxy / std::sqrt(vx * vy) : 0.0;
    }
    return s;
}

}  // namespace alignd::twin
