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

double normal_quantile(double p) {
    // P. J. Acklam, "An algorithm for computing the inverse normal cumulative distribution function".
    static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                   1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
    static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                   6.680131188771972e+01, -1.328068155288572e+01};
    static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                   -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
    static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                   3.754408661907416e+00};
    if (p <= 0) return -HUGE_VAL;
    if (p >= 1) return HUGE_VAL;
    const double plow = 0.02425;
    if (p < plow) {
        const double q = std::sqrt(-2 * std::log(p));
        return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    if (p > 1 - plow) return -normal_quantile(1 - p);
    const double q = p - 0.5, r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

}  // namespace alignd::imaging::robust
