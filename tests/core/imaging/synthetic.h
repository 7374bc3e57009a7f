// Test support: a seeded generator of camera frames whose truth is known: Gaussian spots (round or
// elliptical, rotated), flat or gradient background, photon (Poisson) and read noise, hot pixels and
// clusters, dead rows, saturation at the type's full scale.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace alignd::test::imaging {

struct SpotSpec {
    double x = 0, y = 0;  // centre (pixel centres at integer coordinates)
    double sigma_major = 5, sigma_minor = 5;
    double angle = 0;         // radians, major axis from +x towards +y
    double amplitude = 1000;  // peak, counts above background
};

struct FrameSpec {
    int width = 256, height = 256;
    std::vector<SpotSpec> spots;
    double background = 100;                // counts at the frame centre
    double gradient_x = 0, gradient_y = 0;  // counts per pixel
    bool poisson = true;                    // photon noise on signal + background (gain 1)
    double read_noise = 5;                  // counts rms, Gaussian
    double hot_fraction = 0;                // of all pixels, set to hot_value
    int hot_cluster = 1;                    // 1: single pixels; 2: 2x2 clusters
    double hot_value = 65535;
    std::vector<int> dead_rows;  // rows read as 0
    double full_scale = 65535;   // values clip here (saturation)
    std::uint64_t seed = 1;
};

// The moments the analysis should recover for one spot (point-sampled Gaussian, so its pixel
// moments equal the continuous ones to far below the tolerances).
struct Truth {
    double flux, cx, cy, sigma_x, sigma_y, covariance_xy, correlation;
};

template <class T>
std::vector<T> quantize(const std::vector<double>& v) {
    std::vector<T> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<T>(v[i] < 0 ? 0 : v[i] + 0.5);
    return out;
}

inline Truth truth(const SpotSpec& s) {
    const double c = std::cos(s.angle), sn = std::sin(s.angle);
    const double a2 = s.sigma_major * s.sigma_major, b2 = s.sigma_minor * s.sigma_minor;
    Truth t;
    t.flux = 2 * M_PI * s.sigma_major * s.sigma_minor * s.amplitude;
    t.cx = s.x;
    t.cy = s.y;
    const double vxx = a2 * c * c + b2 * sn * sn, vyy = a2 * sn * sn + b2 * c * c;
    t.covariance_xy = (a2 - b2) * sn * c;
    t.sigma_x = std::sqrt(vxx);
    t.sigma_y = std::sqrt(vyy);
    t.correlation = t.covariance_xy / (t.sigma_x * t.sigma_y);
    return t;
}

// Peak amplitude whose peak-pixel signal-to-noise (signal over the total noise at the peak:
// sqrt(A + background + read_noise^2) with photon noise) is `snr`.
inline double amplitude_for_snr(double snr, double background, double read_noise, bool poisson = true) {
    const double s2 = snr * snr, floor = (poisson ? background : 0) + read_noise * read_noise;
    if (!poisson) return snr * std::sqrt(floor);
    return 0.5 * (s2 + std::sqrt(s2 * s2 + 4 * s2 * floor));  // A^2 = s2 (A + floor)
}

// Counts before quantization (clipped at full scale); hot pixels, dead rows applied last.
inline std::vector<double> render(const FrameSpec& f) {
    std::mt19937_64 rng(f.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    const std::size_t W = static_cast<std::size_t>(f.width);
    std::vector<double> img(W * static_cast<std::size_t>(f.height));
    const double xc = 0.5 * (f.width - 1), yc = 0.5 * (f.height - 1);
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x)
            img[y * W + x] = f.background + f.gradient_x * (x - xc) + f.gradient_y * (y - yc);
    for (const SpotSpec& s : f.spots) {
        const Truth t = truth(s);
        // Inverse covariance for the quadratic form.
        const double vxx = t.sigma_x * t.sigma_x, vyy = t.sigma_y * t.sigma_y, vxy = t.covariance_xy;
        const double det = vxx * vyy - vxy * vxy;
        const double ixx = vyy / det, iyy = vxx / det, ixy = -vxy / det;
        const double reach = 9 * s.sigma_major;
        const int x0 = std::max(0, static_cast<int>(s.x - reach)),
                  x1 = std::min(f.width - 1, static_cast<int>(s.x + reach) + 1);
        const int y0 = std::max(0, static_cast<int>(s.y - reach)),
                  y1 = std::min(f.height - 1, static_cast<int>(s.y + reach) + 1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const double dx = x - s.x, dy = y - s.y;
                img[y * W + x] +=
                    s.amplitude * std::exp(-0.5 * (ixx * dx * dx + 2 * ixy * dx * dy + iyy * dy * dy));
            }
    }
    for (double& v : img) {
        double c = std::max(0.0, v);
        if (f.poisson) {
            // Knuth's method for small means, the normal limit (error O(1/sqrt(mean))) above 50.
            if (c < 50) {
                const double L = std::exp(-c);
                double p = 1;
                int k = -1;
                std::uniform_real_distribution<double> u(0, 1);
                do {
                    ++k;
                    p *= u(rng);
                } while (p > L);
                c = k;
            } else {
                c = std::max(0.0, std::round(c + std::sqrt(c) * normal(rng)));
            }
        }
        if (f.read_noise > 0) c += f.read_noise * normal(rng);
        v = c;
    }
    if (f.hot_fraction > 0) {
        const std::size_t count = static_cast<std::size_t>(f.hot_fraction * static_cast<double>(img.size()) /
                                                           (f.hot_cluster * f.hot_cluster));
        std::uniform_int_distribution<int> ux(0, f.width - f.hot_cluster), uy(0, f.height - f.hot_cluster);
        for (std::size_t i = 0; i < count; ++i) {
            const int x = ux(rng), y = uy(rng);
            for (int dy = 0; dy < f.hot_cluster; ++dy)
                for (int dx = 0; dx < f.hot_cluster; ++dx) img[(y + dy) * W + x + dx] = f.hot_value;
        }
    }
    for (int r : f.dead_rows)
        for (int x = 0; x < f.width; ++x) img[r * W + x] = 0;
    for (double& v : img) v = std::min(v, f.full_scale);
    return img;
}

}  // namespace alignd::test::imaging
