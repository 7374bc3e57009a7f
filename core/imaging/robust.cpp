#include "core/imaging/robust.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace alignd::imaging::robust {

double quantile(std::span<float> s, double q) {
    const std::size_t n = s.size();
    if (n == 0) return std::nan("");
    q = std::clamp(q, 0.0, 1.0);
    const std::size_t k = std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n - 1) + 0.5));
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
    const float v = s[k];
    // Ties: count the values below and equal to v (nth_element leaves smaller ones before k).
    std::size_t below = 0, equal = 0;
    for (std::size_t i = 0; i < n; ++i) {
        below += s[i] < v;
        equal += s[i] == v;
    }
    if (equal <= 1) return v;
    // The empirical CDF rises from below/n to (below+equal)/n across [v - 1/2, v + 1/2].
    const double frac =
        (q * static_cast<double>(n) - static_cast<double>(below)) / static_cast<double>(equal);
    return static_cast<double>(v) + std::clamp(frac, 0.0, 1.0) - 0.5;
}

double mad_sigma(std::span<float> s, double center) {
    for (float& v : s) v = static_cast<float>(std::fabs(static_cast<double>(v) - center));
    return 1.482602218505602 * quantile(s, 0.5);
}

double clipped_mean(std::span<const float> s, double center, double sigma, double k, int iterations) {
    if (s.empty()) return std::nan("");
    if (!(sigma > 0)) return center;
    for (int it = 0; it < iterations; ++it) {
        const double lo = center - k * sigma, hi = center + k * sigma;
        double sum = 0;
        std::size_t count = 0;
        for (float v : s) {
            if (v >= lo && v <= hi) {
                sum += v;
                ++count;
            }
        }
        if (count == 0) break;
        center = sum / static_cast<double>(count);
    }
    return center;
}

}  // namespace alignd::imaging::robust
