// The analysis pipeline (docs/imaging.md has the conventions and the reasoning):
//   1. background plane and noise from the ROI border (or low quantiles), sampled;
//   2. the scale of 3x3-median residuals, sampled;
//   3. one pass over the ROI: read (+ luminance, - dark) into a 3-row ring, 3x3 median, hot/dead
//      pixel replacement, background subtraction into the working frame, peak, saturation, and
//      (when the threshold is known) the runs above threshold for the spot finder;
//   4. spots (connected components), the main spot's thresholded moments start the window;
//   5. ISO 11146-3 iterative integration window: moments and projections over the window;
//   6. Gaussian + pedestal fit of the projections; 7. quality labels.
#include "core/imaging/analyzer.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/imaging/gaussian2d_fit.h"
#include "core/imaging/profile_fit.h"
#include "core/imaging/robust.h"
#include "core/imaging/row_sums.h"
#include "core/imaging/spots.h"
#include "core/sampling/normal_base_samples.h"

namespace alignd::imaging {
namespace {

// For Gaussian noise, 1.4826 MAD of p - median3x3(p) is 0.864 sigma (measured on 2e6 draws).
constexpr double kResidualToNoise = 0.864;

using RowReader = void (*)(const ImageView&, int y, int x0, int n, float* out, std::uint8_t* sat,
                           float level);

template <class T>
void read_row(const ImageView& v, int y, int x0, int n, float* out, std::uint8_t* sat, float level) {
    const T* base = static_cast<const T*>(v.data);
    const std::size_t w = static_cast<std::size_t>(v.width);
    const std::size_t h = static_cast<std::size_t>(v.height);
    const std::size_t row = static_cast<std::size_t>(y);
    if (v.color == ColorMode::mono) {
        const T* p = base + row * w + static_cast<std::size_t>(x0);
        for (int i = 0; i < n; ++i) out[i] = static_cast<float>(p[i]);
        if (sat)
            for (int i = 0; i < n; ++i) sat[i] = static_cast<float>(p[i]) >= level;
        return;
    }
    const T *r, *g, *b;
    std::size_t step = 1;
    if (v.color == ColorMode::rgb1) {
        r = base + (row * w + static_cast<std::size_t>(x0)) * 3;
        g = r + 1;
        b = r + 2;
        step = 3;
    } else if (v.color == ColorMode::rgb2) {
        r = base + row * w * 3 + static_cast<std::size_t>(x0);
        g = r + w;
        b = r + 2 * w;
    } else {
        r = base + row * w + static_cast<std::size_t>(x0);
        g = r + w * h;
        b = g + w * h;
    }
    for (int i = 0; i < n; ++i) {
        const std::size_t k = static_cast<std::size_t>(i) * step;
        const float R = static_cast<float>(r[k]), G = static_cast<float>(g[k]), B = static_cast<float>(b[k]);
        out[i] = 0.299f * R + 0.587f * G + 0.114f * B;
        if (sat) sat[i] = std::max(R, std::max(G, B)) >= level;
    }
}

RowReader reader_for(PixelType t) {
    switch (t) {
        case PixelType::u8:
            return &read_row<std::uint8_t>;
        case PixelType::u16:
            return &read_row<std::uint16_t>;
        case PixelType::i16:
            return &read_row<std::int16_t>;
        case PixelType::i32:
            return &read_row<std::int32_t>;
        case PixelType::u32:
            return &read_row<std::uint32_t>;
        case PixelType::f32:
            return &read_row<float>;
        case PixelType::f64:
            return &read_row<double>;
    }
    throw InvalidInput("unknown pixel type");
}

inline float min3(float a, float b, float c) {
    return std::min(a, std::min(b, c));
}
inline float max3(float a, float b, float c) {
    return std::max(a, std::max(b, c));
}
inline float med3(float a, float b, float c) {
    return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

// The 3x3 median by sorted columns: median9 = med3(max of the column lows, med3 of the column
// mids, min of the column highs) (Paeth's network; exact). Columns a, b, c are (up, cur, down).
inline float median9(const float* up, const float* cur, const float* down) {
    float lo[3], mid[3], hi[3];
    for (int k = 0; k < 3; ++k) {
        const float a = up[k], b = cur[k], c = down[k];
        const float l = std::min(a, b), h = std::max(a, b);
        lo[k] = std::min(l, c);
        hi[k] = std::max(h, c);
        mid[k] = std::max(l, std::min(h, c));
    }
    return med3(max3(lo[0], lo[1], lo[2]), med3(mid[0], mid[1], mid[2]), min3(hi[0], hi[1], hi[2]));
}

// Column medians of the 3-row neighbourhood, for the candidate bound below.
void column_median(const float* __restrict up, const float* __restrict cur, const float* __restrict down,
                   int count, float* __restrict mid) {
    for (int X = 0; X < count; ++X) mid[X] = med3(up[X], cur[X], down[X]);
}

// The candidate bound: a pixel may be an outlier. The exact test
// (replace_outliers) needs the 3x3 median; this one only bounds on it: each column has two of its
// three values at or below its median, so at least six of the nine are at or below the largest
// column median and at least six at or above the smallest:
//   lo = min(column medians) <= median9 <= max(column medians) = hi.
// With r = v - median9 and s = |median9 - b| >= median9 - b >= lo - b (contrast c >= 0):
//   hot  (r > kr and r > c s)        implies  v - lo > kr and v - lo > c (lo - b);
//   dead (-r > kr and -r > c s / 2)  implies  hi - v > kr and hi - v > (c / 2) (lo - b).
// Float rounding is monotone, so every implication holds for the rounded values too: the bound
// flags every pixel the exact test replaces, without slack. A single hot pixel moves no
// neighbour's bound (unlike min/max of the nine), so on a camera frame it flags the outliers and
// the far noise tail only, and the exact median runs there.
// In margin form, > 0 iff the pixel is flagged (for finite floats a > b iff fl(a - b) > 0).
inline float candidate_margin(float v, float lo, float hi, float b, float kr, float contrast, float half) {
    const float level = lo - b, up = v - lo, down = hi - v;
    return std::max(std::min(up - kr, up - contrast * level), std::min(down - kr, down - half * level));
}

// Writes the background-subtracted row and lists the blocks of eight pixels (by first index) that
// hold a flagged pixel; returns how many. Eigen fixed-size lanes (two SSE registers per block).
int subtract_and_flag(const float* cur, const float* mid, const float* ramp, int n, float row_bg, float gx,
                      float kr, float contrast, float* out, int* blocks) {
    using Lane = Eigen::Array<float, 8, 1>;
    using In = Eigen::Map<const Lane, Eigen::Unaligned>;
    using Out = Eigen::Map<Lane, Eigen::Unaligned>;
    const float half = 0.5f * contrast;
    int count = 0, x0 = 0;
    for (; x0 + 8 <= n; x0 += 8) {
        const In v(cur + 1 + x0), m0(mid + x0), m1(mid + x0 + 1), m2(mid + x0 + 2);
        const Lane lo = m0.min(m1).min(m2), hi = m0.max(m1).max(m2);
        const Lane b = row_bg + gx * In(ramp + x0);
        const Lane level = lo - b, up = v - lo, down = hi - v;
        Out(out + x0) = v - b;
        const Lane margin = (up - kr).min(up - contrast * level).max((down - kr).min(down - half * level));
        if ((margin > 0.0f).any()) blocks[count++] = x0;
    }
    bool tail = false;
    for (int x = x0; x < n; ++x) {
        const float v = cur[x + 1], b = row_bg + gx * ramp[x];
        out[x] = v - b;
        tail = tail || candidate_margin(v, min3(mid[x], mid[x + 1], mid[x + 2]),
                                        max3(mid[x], mid[x + 1], mid[x + 2]), b, kr, contrast, half) > 0;
    }
    if (tail) blocks[count++] = x0;
    return count;
}

// A replaced pixel of the working frame (column, cleaned background-subtracted value).
struct Patch {
    int x;
    float value;
};

// The exact test on the flagged pixels of the listed blocks: a pixel is replaced by its median when
// |r| > kr and (r > c s, hot, or -r > c s / 2, dead), r = v - median9, s = |median9 - b|. A sampled
// Gaussian of sigma >= 1.5 px never has a pixel 0.56 s above its neighbourhood median, nor one far
// below it. Returns the replaced pixels; `sat` (may be null) loses the replaced ones, and
// `saturated` (may be null) counts one less for each replaced pixel at or above sat_level;
// `patches` (may be null) receives every replacement, its column shifted by x_offset.
int replace_outliers(const float* up, const float* cur, const float* down, const float* mid,
                     const int* blocks, int count, const float* ramp, int n, float row_bg, float gx, float kr,
                     float contrast, float* out, std::uint8_t* sat, float sat_level = 0,
                     long* saturated = nullptr, std::vector<Patch>* patches = nullptr, int x_offset = 0) {
    const float half = 0.5f * contrast;
    int replaced = 0;
    for (int i = 0; i < count; ++i) {
        const int x1 = std::min(n, blocks[i] + 8);
        for (int x = blocks[i]; x < x1; ++x) {
            const float v = cur[x + 1];
            const float b = row_bg + gx * ramp[x];
            if (!(candidate_margin(v, min3(mid[x], mid[x + 1], mid[x + 2]),
                                   max3(mid[x], mid[x + 1], mid[x + 2]), b, kr, contrast, half) > 0))
                continue;
            const float med = median9(up + x, cur + x, down + x);
            const float s = std::fabs(med - b);
            const float margin =
                std::min(std::fabs(v - med) - kr, std::max((v - med) - contrast * s, (med - v) - half * s));
            if (margin > 0) {
                out[x] = med - b;
                ++replaced;
                if (sat) sat[x] = 0;
                if (saturated && v >= sat_level) --*saturated;
                if (patches) patches->push_back(Patch{x + x_offset, out[x]});
            }
        }
    }
    return replaced;
}

int count_set(const std::uint8_t* __restrict flags, int n) {
    int count = 0;
    for (int x = 0; x < n; ++x) count += flags[x];
    return count;
}

// The integer pass over one row of a uint8/uint16 mono frame without a dark frame (values exact in
// float), in one kernel: the candidate pre-filter, the background-subtracted row, its maximum and
// the saturation count.
//
// Pre-filter: both outlier tests of candidate_margin need up = v - lo > kr (hot) or
// down = hi - v > kr (dead), lo and hi the smallest and largest of the three column medians; for
// integers up > kr iff up > floor(kr). So a block of pixels none of which passes this integer test
// holds no candidate, and the float bound and the exact test run only in the blocks it lists (a
// superset: the replaced set is the same). Min/max networks on 32 bytes of lanes (16 uint16 or 32
// uint8) per operation, med3 = max(min(a, b), min(max(a, b), c)); up > k iff v > lo + k and
// down > k iff hi > v + k, the sums saturating at max(T) (where they saturate, up or down cannot
// exceed k). The contrast terms bound too, when shift >= 0: with b <= B on the row (B an integer)
// and 2^-shift <= c, c (lo - b) >= 2^-shift (lo - B), so a hot pixel has up > ((lo - B) >> shift) - 1
// and a dead one down > ((lo - B) >> (shift + 1)) - 1 (floors; the - 1 covers the float rounding
// of c (lo - b), well under a count). This keeps a bright beam's photon noise (above kr, far below
// the contrast) out of the flagged blocks. `mid` receives the integer column medians (mid[X] of
// column X - 1, edges replicated), `blocks` the first pixel of every flagged block of 32 / sizeof(T)
// pixels.
//
// The row: out = float(v) - (b_row + gx x), the float path's expression. The returned maximum is
// over the unflagged blocks only (-inf if none): the caller adds the flagged blocks' maxima after
// their replacements. Saturation: v >= level in float iff v >= sat_from for integers (sat_from >
// max(T) when none can be).
template <class T>
struct Lanes {
    typedef T type __attribute__((vector_size(32)));
    static constexpr int count = 32 / sizeof(T);
};

// The body for one combination of the row's switches (compile-time, so the block loop carries no
// tests of them and keeps its registers); pass_body picks it.
template <class T, bool reject, bool write_out, bool sat_lanes>
[[gnu::always_inline]] inline float pass_impl(const T* __restrict up, const T* __restrict cur,
                                              const T* __restrict down, int n, T kr, T bmax, int shift,
                                              T* __restrict mid, int* blocks, int* block_count, float row_bg,
                                              float gx, const float* __restrict ramp, float* __restrict out,
                                              unsigned sat_from, long* saturated) {
    using V = typename Lanes<T>::type;
    constexpr int L = Lanes<T>::count;
    typedef float F __attribute__((vector_size(32)));
    typedef T R __attribute__((vector_size(8 * sizeof(T))));
    // Loads by memcpy into locals: no function returns a 32-byte vector (that would change the
    // ABI of the portable build).
#define ALIGND_LOAD(var, ptr) \
    V var;                    \
    std::memcpy(&var, ptr, sizeof var)
    constexpr float kLow = -std::numeric_limits<float>::infinity();
    int x = 0;
    if (reject) {
        for (; x + L <= n; x += L) {
            ALIGND_LOAD(a, up + x);
            ALIGND_LOAD(b, cur + x);
            ALIGND_LOAD(c, down + x);
            const V l = a < b ? a : b, h = a < b ? b : a;
            const V hc = h < c ? h : c;
            const V m = l < hc ? hc : l;
            std::memcpy(mid + 1 + x, &m, sizeof m);
        }
        for (; x < n; ++x) {
            const T a = up[x], b = cur[x], c = down[x];
            mid[1 + x] = std::max(std::min(a, b), std::min(std::max(a, b), c));
        }
        mid[0] = mid[1];
        mid[n + 1] = mid[n];
    }
    V k, B, one, zero;
    for (int i = 0; i < L; ++i) {
        k[i] = kr;
        B[i] = bmax;
        one[i] = 1;
        zero[i] = 0;
    }
    const bool contrast = shift >= 0;
    const int sh = contrast ? shift : 0;
    F fmax;
    for (int i = 0; i < 8; ++i) fmax[i] = kLow;
    V imax = zero;
    bool seen = false;  // an unflagged block went into imax
    // Saturation counted in the blocks' lanes (v >= from: max(v, from) == v), each lane counting
    // at most one pixel per block, so a lane cannot wrap when the row has fewer than max(T) blocks
    // (otherwise the separate count below runs).
    V sat_from_v = zero, sat_count = zero;
    if (sat_lanes)
        for (int i = 0; i < L; ++i) sat_from_v[i] = static_cast<T>(sat_from);
    int count = 0;
    x = 0;
    // One block at xb: its out values and maxima (float b##j, integer bi##j), and its candidate
    // lanes f##j (none when not rejecting).
#define ALIGND_BLOCK(j, xb)                                                      \
    F b##j = fmax;                                                               \
    V bi##j = zero;                                                              \
    V f##j = zero;                                                               \
    if (write_out) {                                                             \
        for (int c = 0; c < L; c += 8) {                                         \
            R raw;                                                               \
            F r;                                                                 \
            std::memcpy(&raw, cur + (xb) + c, sizeof raw);                       \
            std::memcpy(&r, ramp + (xb) + c, sizeof r);                          \
            const F val = __builtin_convertvector(raw, F) - (row_bg + gx * r);   \
            std::memcpy(out + (xb) + c, &val, sizeof val);                       \
            b##j = b##j < val ? val : b##j;                                      \
        }                                                                        \
    }                                                                            \
    {                                                                            \
        ALIGND_LOAD(v, cur + (xb));                                              \
        bi##j = v;                                                               \
        if (sat_lanes) sat_count -= (V)((v > sat_from_v ? v : sat_from_v) == v); \
        if (reject) {                                                            \
            ALIGND_LOAD(m0, mid + (xb));                                         \
            ALIGND_LOAD(m1, mid + (xb) + 1);                                     \
            ALIGND_LOAD(m2, mid + (xb) + 2);                                     \
            const V lo01 = m0 < m1 ? m0 : m1, hi01 = m0 < m1 ? m1 : m0;          \
            const V lo = lo01 < m2 ? lo01 : m2, hi = hi01 < m2 ? m2 : hi01;      \
            /* up > k iff v > sat(lo + k), down > k iff hi > sat(v + k)  */      \
            /* (saturating differences max(a, b) - b): nonzero lanes flag */     \
            const V up = (v > lo ? v : lo) - lo, dn = (hi > v ? hi : v) - v;     \
            const V ud = up > dn ? up : dn;                                      \
            f##j = (ud > k ? ud : k) - k;                                        \
        }                                                                        \
    }
    // The contrast terms, only where the kr test flagged (their thresholds are >= k, so the refined
    // lanes are a subset): the exact flags of the bound above, off the common path.
#define ALIGND_REFINE(j, xb)                                                        \
    {                                                                               \
        ALIGND_LOAD(v, cur + (xb));                                                 \
        ALIGND_LOAD(m0, mid + (xb));                                                \
        ALIGND_LOAD(m1, mid + (xb) + 1);                                            \
        ALIGND_LOAD(m2, mid + (xb) + 2);                                            \
        const V lo01 = m0 < m1 ? m0 : m1, hi01 = m0 < m1 ? m1 : m0;                 \
        const V lo = lo01 < m2 ? lo01 : m2, hi = hi01 < m2 ? m2 : hi01;             \
        const V level = lo > B ? lo - B : zero;                                     \
        const V lh = level >> sh, ld = level >> (sh + 1);                           \
        const V lh1 = lh > one ? lh - one : zero, ld1 = ld > one ? ld - one : zero; \
        const V th = lh1 > k ? lh1 : k, td = ld1 > k ? ld1 : k;                     \
        const V up = (v > lo ? v : lo) - lo, dn = (hi > v ? hi : v) - v;            \
        f##j = ((up > th ? up : th) - th) | ((dn > td ? dn : td) - td);             \
    }
    auto any = [](const V& f) {
        std::uint64_t word[4];
        static_assert(sizeof f == sizeof word);
        std::memcpy(word, &f, sizeof word);
        return (word[0] | word[1] | word[2] | word[3]) != 0;
    };
    auto keep = [&](const F& b, const V& bi) {  // an unflagged block's maxima
        fmax = fmax < b ? b : fmax;
        imax = imax < bi ? bi : imax;
        seen = true;
    };
    // Two blocks per test: candidates are rare, so the common case reduces one mask per 2 L pixels.
    for (; x + 2 * L <= n; x += 2 * L) {
        ALIGND_BLOCK(0, x)
        ALIGND_BLOCK(1, x + L)
        if (contrast && any(f0 | f1)) {
            ALIGND_REFINE(0, x)
            ALIGND_REFINE(1, x + L)
        }
        if (!any(f0 | f1)) {
            keep(b0 < b1 ? b1 : b0, bi0 < bi1 ? bi1 : bi0);
        } else {
            if (any(f0))
                blocks[count++] = x;
            else
                keep(b0, bi0);
            if (any(f1))
                blocks[count++] = x + L;
            else
                keep(b1, bi1);
        }
    }
    for (; x + L <= n; x += L) {
        ALIGND_BLOCK(0, x)
        if (contrast && any(f0)) ALIGND_REFINE(0, x)
        if (any(f0))
            blocks[count++] = x;
        else
            keep(b0, bi0);
    }
#undef ALIGND_BLOCK
#undef ALIGND_REFINE
    float row_max = kLow;
    for (int i = 0; i < 8; ++i) row_max = std::max(row_max, fmax[i]);
    if (!write_out && seen) {
        // gx = 0: out = float(v) - row_bg is monotone in v, so the largest v gives the maximum.
        T top_v = 0;
        for (int i = 0; i < L; ++i) top_v = std::max(top_v, static_cast<T>(imax[i]));
        row_max = std::max(row_max, static_cast<float>(top_v) - row_bg);
    }
    bool tail = false;
    float tail_max = kLow;
    for (int t = x; t < n; ++t) {
        out[t] = static_cast<float>(cur[t]) - (row_bg + gx * ramp[t]);
        tail_max = std::max(tail_max, out[t]);
        if (reject) {
            const T lo = std::min(mid[t], std::min(mid[t + 1], mid[t + 2]));
            const T hi = std::max(mid[t], std::max(mid[t + 1], mid[t + 2]));
            const T v = cur[t];
            tail = tail || (v > lo && static_cast<T>(v - lo) > kr) || (hi > v && static_cast<T>(hi - v) > kr);
        }
    }
    if (tail)
        blocks[count++] = x;
    else
        row_max = std::max(row_max, tail_max);
    *block_count = count;
    if (sat_lanes) {
        long sat = 0;
        for (int i = 0; i < L; ++i) sat += static_cast<long>(sat_count[i]);
        const T from = static_cast<T>(sat_from);
        for (int t = x; t < n; ++t) sat += cur[t] >= from;
        *saturated += sat;
    } else if (saturated && sat_from <= std::numeric_limits<T>::max()) {
        const T from = static_cast<T>(sat_from);
        int sat = 0;
        for (int i = 0; i < n; ++i) sat += cur[i] >= from;
        *saturated += sat;
    }
    return row_max;
#undef ALIGND_LOAD
}

template <class T>
[[gnu::always_inline]] inline float pass_body(const T* __restrict up, const T* __restrict cur,
                                              const T* __restrict down, int n, bool reject, T kr, T bmax,
                                              int shift, T* __restrict mid, int* blocks, int* block_count,
                                              float row_bg, float gx, const float* __restrict ramp,
                                              bool write_out, float* __restrict out, unsigned sat_from,
                                              long* saturated) {
    // Saturation counted in the blocks' lanes when a lane cannot wrap (fewer than max(T) blocks).
    const bool sat_lanes = saturated && sat_from <= std::numeric_limits<T>::max() &&
                           n / Lanes<T>::count < static_cast<int>(std::numeric_limits<T>::max());
#define ALIGND_PASS(r, w, s)                                                                             \
    pass_impl<T, r, w, s>(up, cur, down, n, kr, bmax, shift, mid, blocks, block_count, row_bg, gx, ramp, \
                          out, sat_from, saturated)
    if (reject) {
        if (write_out) return sat_lanes ? ALIGND_PASS(true, true, true) : ALIGND_PASS(true, true, false);
        return sat_lanes ? ALIGND_PASS(true, false, true) : ALIGND_PASS(true, false, false);
    }
    if (write_out) return sat_lanes ? ALIGND_PASS(false, true, true) : ALIGND_PASS(false, true, false);
    return sat_lanes ? ALIGND_PASS(false, false, true) : ALIGND_PASS(false, false, false);
#undef ALIGND_PASS
}

// The first index in [0, n) with p[x] > t, n if none; the last one, -1 if none. The largest of 32
// values per test (a reduction the compiler vectorizes) while none qualifies.
template <class T>
int first_above(const T* p, int n, T t) {
    int x = 0;
    for (; x + 32 <= n; x += 32) {
        T top = 0;
        for (int i = 0; i < 32; ++i) top = std::max(top, p[x + i]);
        if (top > t) break;
    }
    while (x < n && !(p[x] > t)) ++x;
    return x;
}
template <class T>
int last_above(const T* p, int n, T t) {
    int x = n;  // p[x..n) holds none
    for (; x >= 32; x -= 32) {
        T top = 0;
        for (int i = 0; i < 32; ++i) top = std::max(top, p[x - 32 + i]);
        if (top > t) break;
    }
    while (x > 0 && !(p[x - 1] > t)) --x;
    return x - 1;
}

// A row of the working frame recomputed from the raw row: the same float expression as the pass
// (float(v) is exact), so a recomputed row equals the one the pass produced, before replacements.
template <class T>
[[gnu::always_inline]] inline void materialize_body(const T* __restrict p, int w, float row_bg, float gx,
                                                    const float* __restrict ramp, float* __restrict out) {
    for (int x = 0; x < w; ++x) out[x] = static_cast<float>(p[x]) - (row_bg + gx * ramp[x]);
}

// The window moments' row sums (row_sums.h) fused with materialize: the 8-block part of a row
// segment, values computed in registers exactly as materialize writes them (patches applied),
// accumulated per lane exactly as row_moments does; the caller reduces the lanes and the tail as
// row_moments does, so the sums are bit-identical without the row ever being stored.
template <class T>
[[gnu::always_inline]] inline void moments_body(const T* __restrict p, int blocks, float row_bg, float gx,
                                                const float* __restrict ramp, const float* __restrict xs,
                                                const float* __restrict xs2, const Patch* patch,
                                                const Patch* patch_end, int x0, float* __restrict lanes) {
    typedef float F __attribute__((vector_size(32)));
    typedef T R __attribute__((vector_size(8 * sizeof(T))));
    F a0 = {}, a1 = {}, a2 = {};
    while (patch < patch_end && patch->x < x0) ++patch;
    // ramp (integers) and xs (half-integers, |x| < 2^22) step by exactly 8 per block, and xs2 is
    // xs * xs in float: all three are recomputed in registers instead of loaded (the same values).
    (void)xs2;
    F r = {}, X = {};
    if (blocks > 0) {
        std::memcpy(&r, ramp, sizeof r);
        std::memcpy(&X, xs, sizeof X);
    }
    for (int b = 0; b < blocks; ++b, r += 8.0f, X += 8.0f) {
        const int i = 8 * b;
        R raw;
        std::memcpy(&raw, p + i, sizeof raw);
        const F X2 = X * X;
        F v = __builtin_convertvector(raw, F) - (row_bg + gx * r);
        if (__builtin_expect(patch < patch_end && patch->x < x0 + i + 8, 0)) {
            // Rare: through memory, so that v stays in a register on the common path.
            float t[8];
            std::memcpy(t, &v, sizeof t);
            for (; patch < patch_end && patch->x < x0 + i + 8; ++patch) t[patch->x - x0 - i] = patch->value;
            std::memcpy(&v, t, sizeof t);
        }
        a0 += v;
        a1 += v * X;
        a2 += v * X2;
    }
    std::memcpy(lanes, &a0, sizeof a0);
    std::memcpy(lanes + 8, &a1, sizeof a1);
    std::memcpy(lanes + 16, &a2, sizeof a2);
}

template <class T>
struct IntKernels {
    float (*pass)(const T*, const T*, const T*, int, bool, T, T, int, T*, int*, int*, float, float,
                  const float*, bool, float*, unsigned, long*);
    void (*materialize)(const T*, int, float, float, const float*, float*);
    void (*moments)(const T*, int, float, float, const float*, const float*, const float*, const Patch*,
                    const Patch*, int, float*);
};

// Each kernel's body compiled for the build's baseline and (x86) for AVX2: GCC vectorizes the
// vector-extension code for the function's own target; no FMA, so float results are identical.
#define ALIGND_KERNELS(suffix, attr)                                                                         \
    template <class T>                                                                                       \
    attr float pass_##suffix(const T* up, const T* cur, const T* down, int n, bool reject, T kr, T bmax,     \
                             int shift, T* mid, int* blocks, int* count, float row_bg, float gx,             \
                             const float* ramp, bool write_out, float* out, unsigned sat_from,               \
                             long* saturated) {                                                              \
        return pass_body<T>(up, cur, down, n, reject, kr, bmax, shift, mid, blocks, count, row_bg, gx, ramp, \
                            write_out, out, sat_from, saturated);                                            \
    }                                                                                                        \
    template <class T>                                                                                       \
    attr void materialize_##suffix(const T* p, int w, float row_bg, float gx, const float* ramp,             \
                                   float* out) {                                                             \
        materialize_body<T>(p, w, row_bg, gx, ramp, out);                                                    \
    }                                                                                                        \
    template <class T>                                                                                       \
    attr void moments_##suffix(const T* p, int blocks, float row_bg, float gx, const float* ramp,            \
                               const float* xs, const float* xs2, const Patch* patch,                        \
                               const Patch* patch_end, int x0, float* lanes) {                               \
        moments_body<T>(p, blocks, row_bg, gx, ramp, xs, xs2, patch, patch_end, x0, lanes);                  \
    }                                                                                                        \
    template <class T>                                                                                       \
    constexpr IntKernels<T> k_##suffix{&pass_##suffix<T>, &materialize_##suffix<T>, &moments_##suffix<T>};

ALIGND_KERNELS(portable, )
#if defined(__x86_64__) || defined(__i386__)
#define ALIGND_IMAGING_AVX2 1
ALIGND_KERNELS(avx2, __attribute__((target("avx2"))))
#endif
#undef ALIGND_KERNELS

// Background b(x, y) = level + gx (x - xc) + gy (y - yc) in ROI-local coordinates.
struct Plane {
    double level = 0, gx = 0, gy = 0, xc = 0, yc = 0;
    double at(double x, double y) const { return level + gx * (x - xc) + gy * (y - yc); }
};

struct Moments {
    double s0 = 0, cx = 0, cy = 0, vxx = 0, vyy = 0, vxy = 0;
    bool ok = false;
};

void set_reason(QualityLabel& l, const char* fmt, auto... args) {
    l.fired = true;
    std::snprintf(l.reason, sizeof l.reason, fmt, args...);
}

}  // namespace

struct Analyzer::Impl {
    AnalysisOptions opt;
    std::vector<float> dark;
    int dark_w = 0, dark_h = 0;

    // Working buffers, sized on the first frame of a given ROI and reused after.
    std::vector<float> work;                // ROI, background-subtracted, bad pixels replaced
    std::vector<float> ring[3];             // raw - dark rows, padded by one pixel each side
    std::vector<std::uint8_t> sat_ring[3];  // raw >= saturation level
    std::vector<float> col_mid;             // column medians of the 3x3 neighbourhood
    std::vector<int> flag_blocks;           // blocks of eight pixels of the row holding a candidate
    std::vector<int> int_blocks;            // blocks of the integer pre-filter holding a candidate
    std::vector<std::uint16_t> mid16;       // integer column medians (uint16 frames)
    std::vector<std::uint8_t> mid8;         // integer column medians (uint8 frames)
    IntKernels<std::uint16_t> k16 = k_portable<std::uint16_t>;
    IntKernels<std::uint8_t> k8 = k_portable<std::uint8_t>;

    void select_kernels(Analyzer::Kernels k) {
        k16 = k_portable<std::uint16_t>;
        k8 = k_portable<std::uint8_t>;
#ifdef ALIGND_IMAGING_AVX2
        if (k == Analyzer::Kernels::best && __builtin_cpu_supports("avx2")) {
            k16 = k_avx2<std::uint16_t>;
            k8 = k_avx2<std::uint8_t>;
        }
#else
        (void)k;
#endif
    }
    // The integer pass keeps no working frame: a row is recomputed from the raw frame (half the
    // bytes of a float frame, and 16 MB less written for 2048x2048) plus its patches.
    bool lazy = false;
    Plane plane;                   // the background of this frame
    std::vector<float> line;       // the pass's current row
    std::vector<float> row_buf;    // work_row's output
    std::vector<Patch> patches;    // replaced pixels, by row
    std::vector<int> patch_begin;  // row y's patches: [patch_begin[y], patch_begin[y + 1])

    // Row y of the cleaned, background-subtracted ROI, columns [x0, x0 + w). Valid until the next call.
    const float* work_row(int y, int x0, int w) {
        if (!lazy) return work.data() + static_cast<std::size_t>(y) * n + x0;
        const float row_bg = static_cast<float>(plane.at(0, y));
        const float gx = static_cast<float>(plane.gx);
        // The same offset modulo 8 floats as the row in a full working frame would have: Eigen's
        // reductions peel to an aligned packet boundary, so the summation order, and with it the
        // round-off, stays that of the working-frame build (both buffers come from operator new).
        float* out = row_buf.data() + ((static_cast<std::size_t>(y) * n + static_cast<std::size_t>(x0)) & 7);
        if (frame->type == PixelType::u16)
            k16.materialize(raw_row<std::uint16_t>(y) + x0, w, row_bg, gx, ramp.data() + x0, out);
        else
            k8.materialize(raw_row<std::uint8_t>(y) + x0, w, row_bg, gx, ramp.data() + x0, out);
        for (int i = patch_begin[y]; i < patch_begin[y + 1]; ++i) {
            const Patch& p = patches[static_cast<std::size_t>(i)];
            if (p.x >= x0 && p.x < x0 + w) out[p.x - x0] = p.value;
        }
        return out;
    }

    // row_moments(work_row(y, x0, w), xs, xs2, w), bit for bit, without storing the row.
    RowSums lazy_row_moments(int y, int x0, int w) {
        const float row_bg = static_cast<float>(plane.at(0, y));
        const float gx = static_cast<float>(plane.gx);
        const Patch* pb = patches.data() + patch_begin[y];
        const Patch* pe = patches.data() + patch_begin[y + 1];
        const int blocks = w / 8;
        alignas(32) float lanes[24];
        // The window's rows are 1-4 kB apart from one another in the frame: the hardware prefetcher
        // restarts on each, so the next row's segment is requested while this one is summed.
        if (y + 1 < m) {
            const char* next =
                static_cast<const char*>(frame->data) +
                (static_cast<std::size_t>(ry + y + 1) * static_cast<std::size_t>(frame->width) +
                 static_cast<std::size_t>(rx + x0)) *
                    bytes_per_sample(frame->type);
            const std::size_t bytes = static_cast<std::size_t>(w) * bytes_per_sample(frame->type);
            for (std::size_t b = 0; b < bytes; b += 64) __builtin_prefetch(next + b);
        }
        if (frame->type == PixelType::u16)
            k16.moments(raw_row<std::uint16_t>(y) + x0, blocks, row_bg, gx, ramp.data() + x0, xs.data(),
                        xs2.data(), pb, pe, x0, lanes);
        else
            k8.moments(raw_row<std::uint8_t>(y) + x0, blocks, row_bg, gx, ramp.data() + x0, xs.data(),
                       xs2.data(), pb, pe, x0, lanes);
        using Lane = Eigen::Array<float, 8, 1>;
        const Eigen::Map<const Lane> a0(lanes), a1(lanes + 8), a2(lanes + 16);
        RowSums rs{a0.cast<double>().sum(), a1.cast<double>().sum(), a2.cast<double>().sum()};
        const int tail = 8 * blocks;
        if (tail < w) {
            const float* v = work_row(y, x0 + tail, w - tail);
            for (int i = tail; i < w; ++i) {
                rs.s0 += v[i - tail];
                rs.s1 += static_cast<double>(v[i - tail]) * xs[i];
                rs.s2 += static_cast<double>(v[i - tail]) * xs2[i];
            }
        }
        return rs;
    }

    template <class T>
    const T* raw_row(int y) const {
        return static_cast<const T*>(frame->data) +
               static_cast<std::size_t>(ry + y) * static_cast<std::size_t>(frame->width) +
               static_cast<std::size_t>(rx);
    }
    std::vector<float> ramp;                  // x = 0..n-1
    std::vector<float> samples, tmp, bx, by;  // background and residual samples
    std::vector<float> xs, xs2;               // window column coordinates and their squares
    // Row sums of the window moments kept within a frame, for a few column ranges: the ISO
    // iteration's windows mostly differ in a few rows, and the pass after the pedestal repeats the
    // last window (the pedestal is removed from the totals, not the rows). A row's sums depend only
    // on the frame, the row and the columns, so a kept one is the one recomputing would give.
    struct RowSumsCache {
        int x0 = -1, x1 = -1;
        unsigned frame = 0, last_use = 0;
        std::vector<RowSums> sums;
        std::vector<unsigned> stamp;  // == frame where sums[y] is valid
    };
    std::array<RowSumsCache, 4> row_cache;
    unsigned frame_serial = 0, cache_clock = 0;
    std::vector<double> proj_x, proj_y;
    std::vector<float> fit2d_values;    // the 2-D fit's window, row by row
    std::vector<double> fit2d_scratch;  // its Gaussian factors (two per pixel)
    std::vector<float> col_buf;         // column sums of the window (a vector: keeps its capacity)
    SpotFinder spot_finder;

    // Per-frame state.
    const ImageView* frame = nullptr;
    RowReader reader = nullptr;
    int rx = 0, ry = 0, n = 0, m = 0;
    float level = 0;
    bool check_sat = false;

    void load(int y, float* out, std::uint8_t* sat, int x0, int count) const {
        reader(*frame, ry + y, rx + x0, count, out, sat, level);
        if (!dark.empty()) {
            const float* d = dark.data() +
                             static_cast<std::size_t>(ry + y) * static_cast<std::size_t>(dark_w) +
                             static_cast<std::size_t>(rx + x0);
            for (int i = 0; i < count; ++i) out[i] -= d[i];
        }
    }

    Plane border_background(double& noise);
    Plane percentile_background(double& noise);
    double residual_scale();
    Moments window_moments(const Rect& r, float threshold);
    double outside_pedestal(const Rect& win, double noise);
    void project(const Rect& r, const Rect& band, float threshold);
    bool fit_profiles(Rect r, float threshold, ProfileFit& fx, ProfileFit& fy, double cx, double cy,
                      double sx, double sy);
    Moments iterate_window(Rect& win, Moments mo, float threshold, int& iterations);
    double pedestal = 0;  // residual background found outside the window, subtracted by window_moments
    Rect window_around(const Moments& mo, double widths) const;
    Rect window_around(const Moments& mo) const {
        return window_around(mo, opt.window_widths);
    }
    BeamStats analyze(const ImageView& f);
};

Plane Analyzer::Impl::border_background(double& noise) {
    const int bw = opt.border_width;
    samples.clear();
    bx.clear();
    by.clear();
    tmp.resize(static_cast<std::size_t>(n));
    // Strips: top, bottom, left, right, each contiguous in `samples` (with its pixels' coordinates
    // in bx, by), strided to about 4k samples per strip (the level is then known to ~sigma/128).
    std::size_t strip_end[4];
    const int sx = std::max(1, n * bw / 4096);
    const int sy = std::max(1, (m - 2 * bw) * bw / 4096);
    auto take = [&](int y, int x0, int count, int stride) {
        load(y, tmp.data(), nullptr, x0, count);
        for (int i = (y % stride); i < count; i += stride) {
            samples.push_back(tmp[i]);
            bx.push_back(static_cast<float>(x0 + i));
            by.push_back(static_cast<float>(y));
        }
    };
    for (int y = 0; y < bw; ++y) take(y, 0, n, sx);
    strip_end[0] = samples.size();
    for (int y = m - bw; y < m; ++y) take(y, 0, n, sx);
    strip_end[1] = samples.size();
    for (int y = bw; y < m - bw; y += sy) take(y, 0, bw, 1);
    strip_end[2] = samples.size();
    for (int y = bw; y < m - bw; y += sy) take(y, n - bw, bw, 1);
    strip_end[3] = samples.size();

    Plane p;
    double med_all = 0, sig = -1;  // of the raw samples, when the gradient test needs them
    p.xc = 0.5 * (n - 1);
    p.yc = 0.5 * (m - 1);
    const double half = 0.5 * (bw - 1);
    if (opt.background_plane && m - 2 * bw >= 1) {
        // The strip medians sit at the strips' centre lines; their differences give the gradient.
        auto strip_median = [&](std::size_t a, std::size_t b) {
            tmp.assign(samples.begin() + static_cast<std::ptrdiff_t>(a),
                       samples.begin() + static_cast<std::ptrdiff_t>(b));
            return robust::median(tmp);
        };
        const double top = strip_median(0, strip_end[0]), bottom = strip_median(strip_end[0], strip_end[1]);
        const double left = strip_median(strip_end[1], strip_end[2]),
                     right = strip_median(strip_end[2], strip_end[3]);
        // A gradient is kept only when the strips disagree by more than three standard errors of
        // their difference (median: 1.2533 sigma / sqrt(N)); a noise-born tilt would otherwise move
        // the centroid of a large window by a tenth of a pixel.
        tmp.assign(samples.begin(), samples.end());
        med_all = robust::median(tmp);
        sig = robust::mad_sigma(tmp, med_all);
        auto se = [&](std::size_t a, std::size_t b) {
            return 1.0 / static_cast<double>(std::max<std::size_t>(1, b - a));
        };
        const double se_lr =
            1.2533 * sig * std::sqrt(se(strip_end[1], strip_end[2]) + se(strip_end[2], strip_end[3]));
        const double se_tb = 1.2533 * sig * std::sqrt(se(0, strip_end[0]) + se(strip_end[0], strip_end[1]));
        if (std::fabs(right - left) > 3 * se_lr) p.gx = (right - left) / ((n - 1 - half) - half);
        if (std::fabs(bottom - top) > 3 * se_tb) p.gy = (bottom - top) / ((m - 1 - half) - half);
    }
    // Residuals about the plane: their median and MAD give the noise, their clipped mean the level.
    // Without a gradient the residuals are the raw samples, whose median and MAD are known already.
    double med = med_all;
    if (p.gx != 0 || p.gy != 0 || sig < 0) {
        for (std::size_t i = 0; i < samples.size(); ++i)
            samples[i] -= static_cast<float>(p.gx * (bx[i] - p.xc) + p.gy * (by[i] - p.yc));
        med = robust::median(samples);
        tmp.assign(samples.begin(), samples.end());
        sig = robust::mad_sigma(tmp, med);
    }
    noise = sig;
    p.level = robust::clipped_mean(samples, med, noise);
    return p;
}

Plane Analyzer::Impl::percentile_background(double& noise) {
    // About 64k samples spread over the ROI.
    const int sy = std::max(1, m / 256);
    const std::size_t rows = static_cast<std::size_t>((m + sy - 1) / sy);
    const int sx = std::max(1, static_cast<int>(static_cast<std::size_t>(n) * rows / 65536));
    samples.clear();
    tmp.resize(static_cast<std::size_t>(n));
    for (int y = 0; y < m; y += sy) {
        load(y, tmp.data(), nullptr, 0, n);
        for (int x = 0; x < n; x += sx) samples.push_back(tmp[x]);
    }
    // For background pixels ~ N(b, sigma): the p and p/4 quantiles fix both b and sigma
    // (beam pixels only raise the upper quantiles, which are not used).
    const double p = opt.background_percentile / 100, p4 = p / 4;
    const double q = robust::quantile(samples, p), q4 = robust::quantile(samples, p4);
    const double zp = sampling::inverse_normal_cdf(p), z4 = sampling::inverse_normal_cdf(p4);
    Plane pl;
    noise = (q - q4) / (zp - z4);
    pl.level = q - zp * noise;
    pl.xc = 0.5 * (n - 1);
    pl.yc = 0.5 * (m - 1);
    return pl;
}

double Analyzer::Impl::residual_scale() {
    if (m < 3 || n < 3) return 0;
    const int rows = std::min(m - 2, 64);
    const int sx = std::max(1, (n - 2) * rows / 8192);
    samples.clear();
    tmp.resize(static_cast<std::size_t>(3 * n));
    float* r0 = tmp.data();
    float* r1 = r0 + n;
    float* r2 = r1 + n;
    for (int k = 0; k < rows; ++k) {
        const int y = 1 + static_cast<int>(static_cast<long>(k) * (m - 2) / rows);
        load(y - 1, r0, nullptr, 0, n);
        load(y, r1, nullptr, 0, n);
        load(y + 1, r2, nullptr, 0, n);
        for (int x = 1 + (k % sx); x < n - 1; x += sx)
            samples.push_back(r1[x] - median9(r0 + x - 1, r1 + x - 1, r2 + x - 1));
    }
    const double center = robust::median(samples);
    return robust::mad_sigma(samples, center);
}

Rect Analyzer::Impl::window_around(const Moments& mo, double widths) const {
    // ISO 11146-3: the integration area is window_widths times the beam width d = 4 sigma, centred.
    const double hx = std::max(2.0, 2.0 * widths * std::sqrt(mo.vxx));
    const double hy = std::max(2.0, 2.0 * widths * std::sqrt(mo.vyy));
    auto clampi = [](double v, int lo, int hi) {
        return static_cast<int>(std::clamp(v, static_cast<double>(lo), static_cast<double>(hi)));
    };
    Rect r;
    r.x0 = clampi(std::floor(mo.cx - hx), 0, n - 1);
    r.x1 = clampi(std::ceil(mo.cx + hx) + 1, 1, n);
    r.y0 = clampi(std::floor(mo.cy - hy), 0, m - 1);
    r.y1 = clampi(std::ceil(mo.cy + hy) + 1, 1, m);
    return r;
}

Moments Analyzer::Impl::window_moments(const Rect& r, float threshold) {
    // Coordinates relative to the window centre keep <x^2> - <x>^2 free of cancellation.
    const int w = r.width();
    const double x_ref = 0.5 * (r.x0 + r.x1 - 1), y_ref = 0.5 * (r.y0 + r.y1 - 1);
    xs.resize(static_cast<std::size_t>(w));
    xs2.resize(static_cast<std::size_t>(w));
    for (int i = 0; i < w; ++i) {
        xs[i] = static_cast<float>(r.x0 + i - x_ref);
        xs2[i] = xs[i] * xs[i];
    }
    Eigen::Map<const Eigen::ArrayXf> X(xs.data(), w), X2(xs2.data(), w);
    RowSumsCache* cache = nullptr;
    if (!opt.threshold_moments) {
        for (RowSumsCache& c : row_cache)
            if (c.frame == frame_serial && c.x0 == r.x0 && c.x1 == r.x1) cache = &c;
        if (!cache) {
            cache = &row_cache[0];
            for (RowSumsCache& c : row_cache)
                if (c.frame != frame_serial || c.last_use < cache->last_use) cache = &c;
            cache->x0 = r.x0;
            cache->x1 = r.x1;
            std::fill(cache->stamp.begin(), cache->stamp.end(), 0u);
            cache->frame = frame_serial;
        }
        cache->last_use = ++cache_clock;
    }
    double S0 = 0, Sx = 0, Sxx = 0, Sy = 0, Syy = 0, Sxy = 0;
    for (int y = r.y0; y < r.y1; ++y) {
        double s0, s1, s2;
        if (cache && cache->stamp[static_cast<std::size_t>(y)] == frame_serial) {
            const RowSums& rs = cache->sums[static_cast<std::size_t>(y)];
            s0 = rs.s0;
            s1 = rs.s1;
            s2 = rs.s2;
        } else if (lazy && !opt.threshold_moments) {
            const RowSums rs = lazy_row_moments(y, r.x0, w);
            s0 = rs.s0;
            s1 = rs.s1;
            s2 = rs.s2;
        } else if (opt.threshold_moments) {
            Eigen::Map<const Eigen::ArrayXf> row(work_row(y, r.x0, w), w);
            const Eigen::ArrayXf::ConstantReturnType zero = Eigen::ArrayXf::Zero(w);
            const auto kept = (row > threshold).select(row, zero);
            s0 = kept.sum();
            s1 = (kept * X).sum();
            s2 = (kept * X2).sum();
        } else {
            const RowSums rs = row_moments(work_row(y, r.x0, w), xs.data(), xs2.data(), w);
            s0 = rs.s0;
            s1 = rs.s1;
            s2 = rs.s2;
        }
        if (cache) {
            cache->sums[static_cast<std::size_t>(y)] = RowSums{s0, s1, s2};
            cache->stamp[static_cast<std::size_t>(y)] = frame_serial;
        }
        const double yd = y - y_ref;
        S0 += s0;
        Sx += s1;
        Sxx += s2;
        Sy += yd * s0;
        Syy += yd * yd * s0;
        Sxy += yd * s1;
    }
    // A residual pedestal p contributes p * sum over the window of 1, x, x^2, y, y^2, x y: removed
    // in closed form (the window is symmetric about the reference point, so odd sums vanish).
    const int h = r.height();
    if (pedestal != 0 && !opt.threshold_moments) {
        double sx2 = 0, sy2 = 0;
        for (int i = 0; i < w; ++i) sx2 += static_cast<double>(xs2[i]);
        for (int y = r.y0; y < r.y1; ++y) sy2 += (y - y_ref) * (y - y_ref);
        S0 -= pedestal * w * h;
        Sxx -= pedestal * sx2 * h;
        Syy -= pedestal * sy2 * w;
    }
    Moments mo;
    mo.s0 = S0;
    if (!(S0 > 0)) return mo;
    const double mx = Sx / S0, my = Sy / S0;
    mo.cx = x_ref + mx;
    mo.cy = y_ref + my;
    mo.vxx = Sxx / S0 - mx * mx;
    mo.vyy = Syy / S0 - my * my;
    mo.vxy = Sxy / S0 - mx * my;
    mo.ok = mo.vxx > 0 && mo.vyy > 0 && std::isfinite(mo.vxx + mo.vyy + mo.vxy);
    return mo;
}

double Analyzer::Impl::outside_pedestal(const Rect& win, double noise) {
    // At most ~64k cleaned pixels of the ROI outside the window, on an even grid.
    const std::size_t outside =
        static_cast<std::size_t>(n) * m - static_cast<std::size_t>(win.width()) * win.height();
    if (outside < 256) return 0;
    const int step =
        std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(outside) / 65536.0))));
    samples.clear();
    samples.reserve(std::min<std::size_t>(static_cast<std::size_t>(n) * m, 4 * 65536));
    for (int y = step / 2; y < m; y += step) {
        const bool in_rows = y >= win.y0 && y < win.y1;
        if (lazy) {
            // Only the sampled pixels, by work_row's expression (a patch where there is one).
            const float row_bg = static_cast<float>(plane.at(0, y));
            const float gx = static_cast<float>(plane.gx);
            const Patch* q = patches.data() + patch_begin[y];
            const Patch* pe = patches.data() + patch_begin[y + 1];
            // A row's patches are in column order and the samples go left to right.
            auto sample_row = [&]<class T>(const T* raw) {
                for (int x = step / 2; x < n; x += step) {
                    if (in_rows && x >= win.x0 && x < win.x1) continue;
                    float v = static_cast<float>(raw[x]) - (row_bg + gx * ramp[x]);
                    while (q < pe && q->x < x) ++q;
                    if (q < pe && q->x == x) v = q->value;
                    samples.push_back(v);
                }
            };
            if (frame->type == PixelType::u16)
                sample_row(raw_row<std::uint16_t>(y));
            else
                sample_row(raw_row<std::uint8_t>(y));
            continue;
        }
        const float* row = work_row(y, 0, n);
        for (int x = step / 2; x < n; x += step) {
            if (in_rows && x >= win.x0 && x < win.x1) continue;
            samples.push_back(row[x]);
        }
    }
    return robust::clipped_mean(samples, 0.0, noise);
}

void Analyzer::Impl::project(const Rect& r, const Rect& band, float threshold) {
    // proj_x: the columns of r summed over the rows of the band; proj_y: the rows of r summed over
    // the columns of the band.
    const bool cut = opt.threshold_moments;
    const int w = r.width(), bh = band.height();
    col_buf.assign(static_cast<std::size_t>(w), 0.0f);
    Eigen::Map<Eigen::ArrayXf> col(col_buf.data(), w);
    for (int y = band.y0; y < band.y1; ++y) {
        Eigen::Map<const Eigen::ArrayXf> row(work_row(y, r.x0, w), w);
        if (cut)
            col += (row > threshold).select(row, Eigen::ArrayXf::Zero(w));
        else
            col += row;
    }
    proj_x.resize(static_cast<std::size_t>(w));
    for (int i = 0; i < w; ++i) proj_x[i] = col[i] - (cut ? 0.0 : pedestal * bh);
    const int bw = band.width();
    proj_y.resize(static_cast<std::size_t>(r.height()));
    for (int y = r.y0; y < r.y1; ++y) {
        Eigen::Map<const Eigen::ArrayXf> row(work_row(y, band.x0, bw), bw);
        proj_y[static_cast<std::size_t>(y - r.y0)] =
            cut ? (row > threshold).select(row, Eigen::ArrayXf::Zero(bw)).sum() : row.sum() - pedestal * bw;
    }
}

bool Analyzer::Impl::fit_profiles(Rect r, float threshold, ProfileFit& fx, ProfileFit& fy, double cx,
                                  double cy, double sx, double sy) {
    // The fit chooses its own window (window_widths x 4 sigma of the fit, refitted until stable),
    // so a noisy moment estimate at low SNR cannot drag it away. Across the profile only a band of
    // +-3 sigma is summed: it holds 99.7 % of a Gaussian's flux but half the background noise of
    // the +-6 sigma window, and the profile of an axis-aligned Gaussian is the same Gaussian for
    // any band (for correlation rho the band lowers the projected variance by 0.027 rho^2).
    constexpr double kBandWidths = 1.5;  // half-width 2 x 1.5 sigma (window_around)
    auto band_for = [&](double bx, double by, double bsx, double bsy) {
        if (!opt.window) return r;
        Moments g;
        g.cx = bx;
        g.cy = by;
        g.vxx = bsx * bsx;
        g.vyy = bsy * bsy;
        return window_around(g, kBandWidths);
    };
    Rect band = band_for(cx, cy, sx, sy);
    for (int pass = 0; pass < 3; ++pass) {
        project(r, band, threshold);
        fx = fit_gaussian_profile(proj_x, r.x0, cx, sx);
        fy = fit_gaussian_profile(proj_y, r.y0, cy, sy);
        if (!fx.ok || !fy.ok) return false;
        Moments g;
        g.cx = cx = fx.center;
        g.cy = cy = fy.center;
        g.vxx = fx.sigma * fx.sigma;
        g.vyy = fy.sigma * fy.sigma;
        sx = fx.sigma;
        sy = fy.sigma;
        const Rect nr = window_around(g);
        const Rect nb = band_for(cx, cy, sx, sy);
        auto same = [](const Rect& a, const Rect& b) {
            return a.x0 == b.x0 && a.x1 == b.x1 && a.y0 == b.y0 && a.y1 == b.y1;
        };
        if (same(nr, r) && same(nb, band)) break;
        r = nr;
        band = nb;
    }
    return true;
}

Moments Analyzer::Impl::iterate_window(Rect& win, Moments mo, float threshold, int& iterations) {
    // The next window is a function of the current one alone, so a window seen before means the
    // iteration cycles from there on: stop at the first repeat. Noise makes cycles of 3-5 windows a
    // pixel or two apart common at low SNR; waiting for window_max_iterations there only costs time.
    auto same = [](const Rect& a, const Rect& b) {
        return a.x0 == b.x0 && a.x1 == b.x1 && a.y0 == b.y0 && a.y1 == b.y1;
    };
    constexpr int kHistory = 32;
    std::array<Rect, kHistory> seen;
    int count = 0;
    for (int it = 1; it <= opt.window_max_iterations; ++it) {
        const Moments next = window_moments(win, threshold);
        ++iterations;
        mo = next;
        // A window whose second moment is not positive holds no beam worth the name; keep it and
        // let the labels speak.
        if (!next.ok) break;
        seen[count++ % kHistory] = win;
        const Rect nw = window_around(mo);
        bool repeat = false;
        for (int k = 0; k < std::min(count, kHistory); ++k) repeat = repeat || same(nw, seen[k]);
        if (repeat || it == opt.window_max_iterations) break;
        win = nw;
    }
    return mo;
}

BeamStats Analyzer::Impl::analyze(const ImageView& f) {
    if (!f.data || f.width <= 0 || f.height <= 0)
        throw InvalidInput("image analysis: empty frame (" + std::to_string(f.width) + "x" +
                           std::to_string(f.height) + ")");
    if (!dark.empty() && (dark_w != f.width || dark_h != f.height))
        throw InvalidInput("image analysis: dark frame is " + std::to_string(dark_w) + "x" +
                           std::to_string(dark_h) + ", the frame " + std::to_string(f.width) + "x" +
                           std::to_string(f.height));
    const Roi& roi = opt.roi;
    rx = roi.x;
    ry = roi.y;
    n = roi.width > 0 ? roi.width : f.width - rx;
    m = roi.height > 0 ? roi.height : f.height - ry;
    if (rx >= f.width || ry >= f.height || n <= 0 || m <= 0 || rx + n > f.width || ry + m > f.height)
        throw InvalidInput("image analysis: roi [" + std::to_string(roi.x) + ", " + std::to_string(roi.y) +
                           ", " + std::to_string(roi.width) + ", " + std::to_string(roi.height) +
                           "] is outside the " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                           " frame");
    if (opt.background == BackgroundMethod::border && 2 * opt.border_width >= std::min(n, m))
        throw InvalidInput("image analysis: border_width " + std::to_string(opt.border_width) +
                           " leaves no interior in a " + std::to_string(n) + "x" + std::to_string(m) +
                           " roi");
    frame = &f;
    reader = reader_for(f.type);
    const double full_scale = opt.saturation_level > 0 ? opt.saturation_level : type_full_scale(f.type);
    check_sat = full_scale > 0 && opt.on(Label::saturated) != LabelEffect::ignore;
    level = static_cast<float>(full_scale);

    BeamStats st;
    st.roi = Rect{rx, ry, rx + n, ry + m};
    for (int i = 0; i < kLabelCount; ++i) {
        st.labels[i].kind = static_cast<Label>(i);
        st.labels[i].effect = opt.effect[i];
    }

    // 1-2. Background and noise; scale of the median residuals.
    double noise = 0;
    Plane bg;
    bg.xc = 0.5 * (n - 1);
    bg.yc = 0.5 * (m - 1);
    if (opt.background == BackgroundMethod::border)
        bg = border_background(noise);
    else if (opt.background == BackgroundMethod::percentile)
        bg = percentile_background(noise);
    const double sigma_r = residual_scale();
    if (opt.background == BackgroundMethod::none || !(noise > 0)) noise = sigma_r / kResidualToNoise;
    st.background = bg.level;
    st.noise = noise;

    // 3. The one full pass.
    const std::size_t npix = static_cast<std::size_t>(n) * static_cast<std::size_t>(m);
    plane = bg;
    // Integer mono frames without a dark frame: the values are exact in float, so the pass runs on
    // the raw rows (integer pre-filter, integer saturation test) and keeps only the replaced pixels.
    lazy =
        dark.empty() && f.color == ColorMode::mono && (f.type == PixelType::u16 || f.type == PixelType::u8);
    if (lazy) {
        line.resize(static_cast<std::size_t>(n));
        row_buf.resize(static_cast<std::size_t>(n) + 8);
        patch_begin.resize(static_cast<std::size_t>(m) + 1);
        patches.clear();
        // Room for 1.6 % replaced pixels (or 4096) up front: growth after warm-up would allocate.
        patches.reserve(std::max<std::size_t>(4096, npix / 64));
    } else {
        work.resize(npix);
    }
    for (int k = 0; k < 3; ++k) {
        ring[k].resize(static_cast<std::size_t>(n) + 2);
        sat_ring[k].resize(static_cast<std::size_t>(n));
    }
    // Window-sized buffers get their largest size (the ROI's) at once, so a window that grows
    // later does not allocate.
    for (auto* v : {&xs, &xs2, &col_buf}) v->reserve(static_cast<std::size_t>(n));
    proj_x.reserve(static_cast<std::size_t>(n));
    proj_y.reserve(static_cast<std::size_t>(m));
    {
        // The 2-D fit's window (+-4 sigma, window_around) is at most this large.
        const std::size_t side = static_cast<std::size_t>(std::ceil(8 * opt.fit_2d_max_sigma)) + 4;
        fit2d_values.reserve(std::min(side * side, npix));
        fit2d_scratch.reserve(2 * std::min(side * side, npix));
    }
    col_mid.resize(static_cast<std::size_t>(n) + 2);
    flag_blocks.resize(static_cast<std::size_t>(n) / 8 + 1);
    if (ramp.size() != static_cast<std::size_t>(n)) {
        ramp.resize(static_cast<std::size_t>(n));
        for (int x = 0; x < n; ++x) ramp[x] = static_cast<float>(x);
    }
    const bool threshold_known = opt.threshold != ThresholdMethod::peak_fraction;
    float threshold = opt.threshold == ThresholdMethod::noise ? static_cast<float>(opt.threshold_k * noise)
                                                              : -std::numeric_limits<float>::infinity();
    spot_finder.begin(n);
    ++frame_serial;  // no row sums of an earlier frame are kept (0 is never a frame's serial)
    if (frame_serial == 0) {
        for (RowSumsCache& c : row_cache) c.frame = 0;
        frame_serial = 1;
    }
    // Every slot sized now: a slot first used on a later frame must not allocate.
    for (RowSumsCache& c : row_cache) {
        c.sums.resize(static_cast<std::size_t>(m));
        c.stamp.resize(static_cast<std::size_t>(m));
    }
    auto load_ring = [&](int y) {
        float* r = ring[y % 3].data();
        load(y, r + 1, check_sat ? sat_ring[y % 3].data() : nullptr, 0, n);
        r[0] = r[1];
        r[n + 1] = r[n];
    };
    const float kr = static_cast<float>(opt.bad_pixel_k * sigma_r);
    const float contrast = static_cast<float>(opt.bad_pixel_contrast);
    const bool reject = opt.reject_bad_pixels && n >= 3 && m >= 3;
    float peak = -std::numeric_limits<float>::infinity();
    int peak_row = 0;
    long rejected = 0, saturated = 0;
    auto finish_row_range = [&](int y, float row_max, const float* out, int x0, int count) {
        if (row_max > peak) {
            peak = row_max;
            peak_row = y;
        }
        if (threshold_known && row_max > threshold && count > 0)
            spot_finder.add_row(y, out, count, threshold, x0);
    };
    auto finish_row = [&](int y, float row_max, const float* out) {
        finish_row_range(y, row_max, out, 0, n);
    };
    // The integer pass (lazy: see work_row), with the same float results as the general one. A NaN
    // kr flags nothing in the float bound, so rejection is then skipped here too.
    auto integer_pass = [&]<class T>(const IntKernels<T>& K, std::vector<T>& mid) {
        constexpr double kMax = std::numeric_limits<T>::max();
        const bool reject_int = reject && kr >= 0;
        const T kr_int = static_cast<T>(reject_int ? std::min(std::floor(static_cast<double>(kr)), kMax) : 0);
        const double lv = std::ceil(static_cast<double>(level));
        const unsigned sat_from = lv <= 0     ? 0u
                                  : lv > kMax ? static_cast<unsigned>(kMax) + 1
                                              : static_cast<unsigned>(lv);
        if (reject_int) {
            int_blocks.resize(static_cast<std::size_t>(n) / 8 + 1);
            mid.resize(static_cast<std::size_t>(n) + 2);
        }
        constexpr int span = 32 / sizeof(T);
        // 2^-shift <= contrast (the float the bound uses), shift + 1 below the lane width; -1: no
        // contrast term (contrast 0 or tiny).
        int shift = -1;
        if (contrast > 0) {
            shift = 0;
            while (shift < 8 * static_cast<int>(sizeof(T)) - 2 && std::ldexp(1.0f, -shift) > contrast)
                ++shift;
            if (std::ldexp(1.0f, -shift) > contrast) shift = -1;
        }
        for (int y = 0; y < m; ++y) {
            const T* up = raw_row<T>(y > 0 ? y - 1 : 0);
            const T* cur = raw_row<T>(y);
            const T* down = raw_row<T>(y + 1 < m ? y + 1 : y);
            // The row after next, requested now: the pass is bound by the frame's first read.
            if (y + 2 < m) {
                const char* ahead = reinterpret_cast<const char*>(raw_row<T>(y + 2));
                for (std::size_t b = 0; b < static_cast<std::size_t>(n) * sizeof(T); b += 64)
                    __builtin_prefetch(ahead + b);
            }
            float* out = line.data();
            patch_begin[static_cast<std::size_t>(y)] = static_cast<int>(patches.size());
            const float row_bg = static_cast<float>(bg.at(0, y));
            const float gx = static_cast<float>(bg.gx);
            // The largest background of the row, at one of its ends (rounding is monotone).
            const double b_top = std::ceil(std::max(static_cast<double>(row_bg + gx * ramp[0]),
                                                    static_cast<double>(row_bg + gx * ramp[n - 1])));
            const bool row_contrast = shift >= 0 && b_top <= kMax;
            const T bmax = static_cast<T>(std::max(0.0, row_contrast ? b_top : 0.0));
            int blocks = 0;
            // With no gradient the kernel only needs the row's largest raw value for its maximum; the row
            // itself is then computed where it is used (flagged blocks here, rows with beam below).
            const bool write_out = gx != 0;
            float row_max = K.pass(up, cur, down, n, reject_int, kr_int, bmax, row_contrast ? shift : -1,
                                   mid.data(), int_blocks.data(), &blocks, row_bg, gx, ramp.data(), write_out,
                                   out, sat_from, check_sat ? &saturated : nullptr);
            // A flagged block: its pixels that pass the integer pre-filter (the kernel's test, kr and
            // contrast terms, scalar) go one by one through the float bound and the exact test of
            // replace_outliers on their own 3x3 neighbourhood in float (columns clamped at the ROI
            // edge, as the ring's replicated edges); by the pre-filter's proof no other pixel of the
            // block can pass the float bound, so the replaced set and values are those of the float
            // path. Patches stay in column order.
            const int kth = static_cast<int>(kr_int);
            const int sh = row_contrast ? shift : -1;
            const int B = static_cast<int>(bmax);
            const T* __restrict md = mid.data();
            for (int i = 0; i < blocks; ++i) {
                const int x0 = int_blocks[i], x1 = std::min(n, x0 + span);
                const std::size_t first_patch = patches.size();
                // Branch-free (the compiler vectorizes it): noise makes these tests unpredictable.
                std::uint8_t pass[span];
                for (int c = 0; c < x1 - x0; ++c) {
                    const int x = x0 + c;
                    const int a = md[x], b = md[x + 1], d = md[x + 2];
                    const int l2 = a < b ? a : b, h2 = a < b ? b : a;
                    const int lo = l2 < d ? l2 : d, hi = h2 < d ? d : h2;
                    const int v = cur[x];
                    int th = kth, td = kth;
                    if (sh >= 0) {
                        const int lvl = lo > B ? lo - B : 0;
                        const int lh = (lvl >> sh) - 1, ld = (lvl >> (sh + 1)) - 1;
                        th = lh > kth ? lh : kth;
                        td = ld > kth ? ld : kth;
                    }
                    pass[c] = static_cast<std::uint8_t>((v > lo + th) | (hi > v + td));
                }
                for (int x = x0; x < x1; ++x) {
                    if (!pass[x - x0]) continue;
                    float nu[3], nc[3], nd[3], nm[3];
                    for (int c = 0; c < 3; ++c) {
                        const int xx = std::clamp(x - 1 + c, 0, n - 1);
                        nu[c] = static_cast<float>(up[xx]);
                        nc[c] = static_cast<float>(cur[xx]);
                        nd[c] = static_cast<float>(down[xx]);
                    }
                    column_median(nu, nc, nd, 3, nm);
                    const int one_block = 0;
                    rejected += replace_outliers(nu, nc, nd, nm, &one_block, 1, ramp.data() + x, 1, row_bg,
                                                 gx, kr, contrast, out + x, nullptr, level,
                                                 check_sat ? &saturated : nullptr, &patches, x);
                }
                if (write_out) {
                    for (int x = x0; x < x1; ++x) row_max = std::max(row_max, out[x]);
                } else {
                    // gx = 0: an unreplaced pixel's value float(v) - row_bg is monotone in v.
                    std::size_t q = first_patch;
                    bool kept = false;
                    T top_v = 0;
                    for (int x = x0; x < x1; ++x) {
                        if (q < patches.size() && patches[q].x == x) {
                            row_max = std::max(row_max, patches[q++].value);
                            continue;
                        }
                        top_v = std::max(top_v, cur[x]);
                        kept = true;
                    }
                    if (kept) row_max = std::max(row_max, static_cast<float>(top_v) - row_bg);
                }
            }
            patch_begin[static_cast<std::size_t>(y) + 1] = static_cast<int>(patches.size());
            const bool beam_row = threshold_known && row_max > threshold;
            if (beam_row && !write_out) {
                // Only the columns that can be above threshold are recomputed and scanned: with
                // gx = 0 a pixel is above iff fl(v - row_bg) > threshold, which needs v > threshold
                // + row_bg (rounding is monotone and threshold a float), so v > t is necessary for
                // t = floor(threshold + row_bg) - 1; replaced pixels above threshold widen the range.
                const double t = std::floor(static_cast<double>(threshold) + static_cast<double>(row_bg)) - 1;
                int xa = 0, xb = n;
                if (t >= 0 && t < kMax) {
                    xa = first_above(cur, n, static_cast<T>(t));
                    xb = last_above(cur, n, static_cast<T>(t)) + 1;
                    for (int i = patch_begin[y]; i < static_cast<int>(patches.size()); ++i) {
                        const Patch& p = patches[static_cast<std::size_t>(i)];
                        if (p.value > threshold) {
                            xa = std::min(xa, p.x);
                            xb = std::max(xb, p.x + 1);
                        }
                    }
                }
                if (xa < xb)
                    finish_row_range(y, row_max, work_row(y, xa, xb - xa), xa, xb - xa);
                else
                    finish_row_range(y, row_max, out, 0, 0);
            } else {
                finish_row(y, row_max, out);
            }
        }
        patch_begin[static_cast<std::size_t>(m)] = static_cast<int>(patches.size());
    };
    if (lazy && f.type == PixelType::u16) {
        integer_pass(k16, mid16);
    } else if (lazy) {
        integer_pass(k8, mid8);
    } else {
        load_ring(0);
        for (int y = 0; y < m; ++y) {
            if (y + 1 < m) load_ring(y + 1);
            const float* up = ring[(y > 0 ? y - 1 : 0) % 3].data();
            const float* cur = ring[y % 3].data();
            const float* down = ring[(y + 1 < m ? y + 1 : y) % 3].data();
            std::uint8_t* sat = sat_ring[y % 3].data();
            float* out = work.data() + static_cast<std::size_t>(y) * n;
            const float row_bg = static_cast<float>(bg.at(0, y));
            const float gx = static_cast<float>(bg.gx);
            if (reject) {
                column_median(up, cur, down, n + 2, col_mid.data());
                const int blocks = subtract_and_flag(cur, col_mid.data(), ramp.data(), n, row_bg, gx, kr,
                                                     contrast, out, flag_blocks.data());
                rejected +=
                    replace_outliers(up, cur, down, col_mid.data(), flag_blocks.data(), blocks, ramp.data(),
                                     n, row_bg, gx, kr, contrast, out, check_sat ? sat : nullptr);
            } else {
                for (int x = 0; x < n; ++x) out[x] = cur[x + 1] - (row_bg + gx * ramp[x]);
            }
            if (check_sat) saturated += count_set(sat, n);
            finish_row(y, Eigen::Map<const Eigen::ArrayXf>(out, n).maxCoeff(), out);
        }
    }
    {
        const float* out = work_row(peak_row, 0, n);
        st.peak_x = rx + static_cast<int>(std::max_element(out, out + n) - out);
        st.peak_y = ry + peak_row;
    }
    st.peak = peak;  // corrected for the pedestal below
    st.rejected_pixels = static_cast<int>(rejected);
    st.saturated_pixels = static_cast<int>(saturated);
    st.snr = noise > 0 ? peak / noise : (peak > 0 ? std::numeric_limits<double>::infinity() : 0.0);
    if (!threshold_known) {
        threshold = static_cast<float>(opt.threshold_fraction * peak);
        for (int y = 0; y < m; ++y) spot_finder.add_row(y, work_row(y, 0, n), n, threshold);
    }

    // 4. Spots: the main one has the largest flux above threshold.
    const std::span<const Spot> spots = spot_finder.finish();
    const Spot* main = nullptr;
    long beam_pixels_all = 0;
    for (const Spot& s : spots) {
        beam_pixels_all += s.pixels;
        if (!main || s.s0 > main->s0) main = &s;
    }
    const Spot* second = nullptr;
    int counted = 0;
    for (const Spot& s : spots) {
        if (s.pixels < opt.min_spot_pixels || !(s.s0 >= opt.spot_min_fraction * main->s0)) continue;
        ++counted;
        if (&s != main && (!second || s.s0 > second->s0)) second = &s;
    }
    st.spots = counted;
    st.beam_pixels = main ? main->pixels : 0;

    // 5. Integration window, started from the main spot's thresholded moments.
    Moments mo;
    if (main && main->s0 > 0) {
        mo.s0 = main->s0;
        mo.cx = main->sx / main->s0;
        mo.cy = main->sy / main->s0;
        mo.vxx = std::max(0.25, main->sxx / main->s0 - mo.cx * mo.cx);
        mo.vyy = std::max(0.25, main->syy / main->s0 - mo.cy * mo.cy);
        mo.ok = true;
    }
    const Moments start = mo;
    Rect win{0, 0, n, m};
    pedestal = 0;
    if (opt.window && mo.ok) {
        win = window_around(mo);
        mo = iterate_window(win, mo, threshold, st.window_iterations);
        // ISO 11146-3 asks for the baseline to be zero inside the window; the border estimate is
        // only good to a fraction of a count, and a 0.3-count offset already moves the second
        // moment of a small spot by percents. The pixels outside the window are the best
        // witnesses of what is left: their clipped mean is the residual pedestal.
        if (mo.ok && opt.background != BackgroundMethod::none) {
            pedestal = outside_pedestal(win, noise);
            if (pedestal != 0) mo = iterate_window(win, mo, threshold, st.window_iterations);
        }
    } else {
        mo = window_moments(win, threshold);
        st.window_iterations = 1;
    }
    st.background = bg.level + pedestal;
    st.window = Rect{rx + win.x0, ry + win.y0, rx + win.x1, ry + win.y1};
    st.flux = mo.s0;
    st.peak -= pedestal;
    st.snr = noise > 0 ? st.peak / noise : st.snr;
    st.centroid_x = rx + mo.cx;
    st.centroid_y = ry + mo.cy;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    st.sigma_x = mo.vxx > 0 ? std::sqrt(mo.vxx) : nan;
    st.sigma_y = mo.vyy > 0 ? std::sqrt(mo.vyy) : nan;
    st.covariance_xy = mo.vxy;
    st.sigma_xy = mo.ok ? mo.vxy / std::sqrt(mo.vxx * mo.vyy) : nan;

    // 6. Projections' Gaussian fits, started from the main spot (stable at low SNR) or the moments.
    st.fit_sigma_x = st.fit_sigma_y = st.fit_centroid_x = st.fit_centroid_y = nan;
    if (opt.gaussian_fit && (start.ok || mo.ok)) {
        const Moments& s0 = start.ok ? start : mo;
        ProfileFit fx, fy;
        st.fit_ok = fit_profiles(opt.window ? window_around(s0) : Rect{0, 0, n, m}, threshold, fx, fy, s0.cx,
                                 s0.cy, std::sqrt(s0.vxx), std::sqrt(s0.vyy));
        if (fx.ok) {
            st.fit_sigma_x = fx.sigma;
            st.fit_centroid_x = rx + fx.center;
        }
        if (fy.ok) {
            st.fit_sigma_y = fy.sigma;
            st.fit_centroid_y = ry + fy.center;
        }
        // A small spot: the 2-D fit over +-4 fit-sigma, started from the projections' fits. The
        // projections sum the band's background noise into every sample; the 2-D fit weighs each
        // pixel once (docs/imaging.md: ~1.03x the Cramer-Rao bound at SNR 10, the projections
        // ~1.4x). Not in threshold_moments mode: a cut would bias the model fit.
        if (st.fit_ok && opt.fit_2d_max_sigma > 0 && !opt.threshold_moments &&
            std::max(fx.sigma, fy.sigma) <= opt.fit_2d_max_sigma) {
            Moments g;
            g.cx = fx.center;
            g.cy = fy.center;
            g.vxx = fx.sigma * fx.sigma;
            g.vyy = fy.sigma * fy.sigma;
            const Rect r = window_around(g, 2.0);
            const int w = r.width(), h = r.height();
            fit2d_values.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
            const float ped = static_cast<float>(pedestal);
            for (int y = r.y0; y < r.y1; ++y) {
                const float* row = work_row(y, r.x0, w);
                float* dst =
                    fit2d_values.data() + static_cast<std::size_t>(y - r.y0) * static_cast<std::size_t>(w);
                for (int i = 0; i < w; ++i) dst[i] = row[i] - ped;
            }
            // The projection's amplitude is A sqrt(2 pi) sigma_y over the band (99.7 % of it).
            const double amp = fx.amplitude / (std::sqrt(2 * M_PI) * fy.sigma);
            fit2d_scratch.resize(2 * fit2d_values.size());
            const Gaussian2dFit f2 = fit_gaussian_2d(fit2d_values, w, h, r.x0, r.y0, fx.center, fy.center,
                                                     fx.sigma, fy.sigma, amp, fit2d_scratch);
            if (f2.ok) {
                st.fit_sigma_x = std::sqrt(f2.vxx);
                st.fit_sigma_y = std::sqrt(f2.vyy);
                st.fit_centroid_x = rx + f2.center_x;
                st.fit_centroid_y = ry + f2.center_y;
                st.fit_2d = true;
            }
        }
    }

    // 7. Quality labels.
    auto active = [&](Label l) { return opt.on(l) != LabelEffect::ignore; };
    QualityLabel* L = st.labels.data();
    if (check_sat && saturated > 0) {
        const double frac =
            static_cast<double>(saturated) / static_cast<double>(std::max<long>(1, beam_pixels_all));
        if (frac > opt.saturated_fraction)
            set_reason(
                L[int(Label::saturated)],
                "%ld pixels (%.3g %% of the %ld above threshold) at or above the saturation level %.6g",
                saturated, 100 * frac, beam_pixels_all, full_scale);
    }
    bool no_beam = false;
    if (active(Label::no_beam) && !(st.snr >= opt.min_snr)) {
        set_reason(L[int(Label::no_beam)],
                   "peak/noise %.3g is below min_snr %.3g (peak %.4g, noise %.4g counts)", st.snr,
                   opt.min_snr, st.peak, st.noise);
        no_beam = true;
    }
    bool too_few = false;
    if (!no_beam && active(Label::too_few_pixels) && st.beam_pixels < opt.min_beam_pixels) {
        set_reason(L[int(Label::too_few_pixels)],
                   "the beam has %d pixels above threshold %.4g (min_beam_pixels %d)", st.beam_pixels,
                   static_cast<double>(threshold), opt.min_beam_pixels);
        too_few = true;
    }
    if (!no_beam && !too_few && !mo.ok && active(Label::no_beam)) {
        set_reason(L[int(Label::no_beam)],
                   "the beam's second moments are not positive in the integration window (flux %.4g)", mo.s0);
        no_beam = true;
    }
    if (!no_beam && active(Label::multiple_spots) && counted > 1 && second)
        set_reason(
            L[int(Label::multiple_spots)],
            "%d spots above threshold; the second, at (%.0f, %.0f), carries %.3g %% of the main spot's flux",
            counted, rx + second->sx / second->s0, ry + second->sy / second->s0, 100 * second->s0 / main->s0);
    if (!no_beam && active(Label::clipped) && main) {
        const int c = opt.clip_margin;
        const char* edge = nullptr;
        for (const Spot& s : spots) {
            if (s.pixels < opt.min_spot_pixels || !(s.s0 >= opt.spot_min_fraction * main->s0)) continue;
            if (s.x0 <= c)
                edge = "left";
            else if (s.x1 >= n - 1 - c)
                edge = "right";
            else if (s.y0 <= c)
                edge = "top";
            else if (s.y1 >= m - 1 - c)
                edge = "bottom";
            if (edge) break;
        }
        if (edge)
            set_reason(L[int(Label::clipped)], "the beam touches the %s edge of the roi [%d, %d, %d, %d]",
                       edge, rx, ry, n, m);
    }
    st.valid = true;
    for (const QualityLabel& l : st.labels)
        if (l.fired && l.effect == LabelEffect::invalid) st.valid = false;
    return st;
}

std::string BeamStats::reasons() const {
    std::string out;
    for (const QualityLabel& l : labels) {
        if (!l.fired) continue;
        if (!out.empty()) out += "; ";
        out += std::string(to_string(l.kind)) + ": " + l.reason;
    }
    return out;
}

Analyzer::Analyzer(AnalysisOptions options) : impl_(std::make_unique<Impl>()) {
    set_options(options);
    impl_->select_kernels(Kernels::best);
}

void Analyzer::set_kernels(Kernels kernels) {
    impl_->select_kernels(kernels);
}
Analyzer::~Analyzer() = default;
Analyzer::Analyzer(Analyzer&&) noexcept = default;
Analyzer& Analyzer::operator=(Analyzer&&) noexcept = default;

void Analyzer::set_options(const AnalysisOptions& options) {
    validate(options);
    impl_->opt = options;
}

const AnalysisOptions& Analyzer::options() const {
    return impl_->opt;
}

void Analyzer::set_dark_frame(const ImageView& d) {
    if (!d.data || d.width <= 0 || d.height <= 0) throw InvalidInput("image analysis: empty dark frame");
    const RowReader rd = reader_for(d.type);
    impl_->dark.resize(static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height));
    for (int y = 0; y < d.height; ++y)
        rd(d, y, 0, d.width, impl_->dark.data() + static_cast<std::size_t>(y) * d.width, nullptr, 0);
    impl_->dark_w = d.width;
    impl_->dark_h = d.height;
}

void Analyzer::clear_dark_frame() {
    impl_->dark.clear();
    impl_->dark_w = impl_->dark_h = 0;
}

bool Analyzer::has_dark_frame() const {
    return !impl_->dark.empty();
}

BeamStats Analyzer::analyze(const ImageView& frame) {
    return impl_->analyze(frame);
}

BeamStats analyze(const ImageView& frame, const AnalysisOptions& options) {
    Analyzer a(options);
    return a.analyze(frame);
}

}  // namespace alignd::imaging
