#include "core/imaging/robust.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace alignd::imaging::robust {
namespace {

// Floats mapped to unsigned keys in the same order (negative: all bits flipped; positive: sign bit
// set), so an order statistic can be found by its key's digits.
inline std::uint32_t key_of(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}
inline float float_of(std::uint32_t k) {
    const std::uint32_t u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
    float f;
    std::memcpy(&f, &u, sizeof f);
    return f;
}

// The k-th smallest value (0-based) by radix selection on the keys, 11 + 11 + 10 bits: three
// counting passes, no reordering, no branch on the data (std::nth_element's partitioning
// mispredicts about every other comparison on noise). The value equals nth_element's s[k]
// for NaN-free samples (the k-th order statistic is one value; -0 and +0 compare equal anyway).
// Camera samples crowd into a few bins, so consecutive increments of one counter wait for each
// other (store to load); four interleaved histograms, summed per bin, break that chain. The
// counts, and so the value, are the same.
float select_kth(std::span<const float> s, std::size_t k) {
    constexpr int kShift[3] = {21, 10, 0};
    constexpr int kBits[3] = {11, 11, 10};
    std::array<std::uint32_t, 4 * 2048> hist;
    std::uint32_t prefix = 0, mask = 0;
    const std::size_t n = s.size();
    for (int pass = 0; pass < 3; ++pass) {
        const std::uint32_t bins = 1u << kBits[pass], digit = bins - 1;
        const int shift = kShift[pass];
        std::fill(hist.begin(), hist.begin() + 4 * bins, 0u);
        std::uint32_t* h0 = hist.data();
        std::uint32_t *h1 = h0 + bins, *h2 = h1 + bins, *h3 = h2 + bins;
        std::size_t i = 0;
        for (; i + 4 <= n; i += 4) {
            const std::uint32_t a = key_of(s[i]), b = key_of(s[i + 1]), c = key_of(s[i + 2]),
                                d = key_of(s[i + 3]);
            h0[(a >> shift) & digit] += (a & mask) == prefix;
            h1[(b >> shift) & digit] += (b & mask) == prefix;
            h2[(c >> shift) & digit] += (c & mask) == prefix;
            h3[(d >> shift) & digit] += (d & mask) == prefix;
        }
        for (; i < n; ++i) {
            const std::uint32_t a = key_of(s[i]);
            h0[(a >> shift) & digit] += (a & mask) == prefix;
        }
        std::uint32_t b = 0;
        for (;; ++b) {
            const std::uint32_t count = h0[b] + h1[b] + h2[b] + h3[b];
            if (k < count) break;
            k -= count;
        }
        prefix |= b << shift;
        mask |= digit << shift;
    }
    return float_of(prefix);
}

}  // namespace

double quantile(std::span<const float> s, double q) {
    const std::size_t n = s.size();
    if (n == 0) return std::nan("");
    q = std::clamp(q, 0.0, 1.0);
    const std::size_t k = std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n - 1) + 0.5));
    const float v = select_kth(s, k);
    // Ties: count the values below and equal to v.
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
        const double next = sum / static_cast<double>(count);
        // The iteration is a function of the centre alone: a fixed point stays one. Integer camera
        // samples reach it early (the clip bounds move without crossing a sample value).
        if (next == center) break;
        center = next;
    }
    return center;
}

}  // namespace alignd::imaging::robust
