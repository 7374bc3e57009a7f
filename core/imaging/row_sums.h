// Sums of v, v x and v x^2 over a row segment in one pass, for the window moments and the spot
// finder's runs. Eight float lanes (two SSE registers, which the compiler forms from the fixed
// inner loop: it does not reassociate a float sum by itself), added in double at the end.
#pragma once

namespace alignd::imaging {

struct RowSums {
    double s0, s1, s2;
};

inline RowSums row_moments(const float* __restrict v, const float* __restrict x, const float* __restrict x2,
                           int w) {
    constexpr int L = 8;
    float a0[L] = {}, a1[L] = {}, a2[L] = {};
    int i = 0;
    for (; i + L <= w; i += L)
        for (int k = 0; k < L; ++k) {
            a0[k] += v[i + k];
            a1[k] += v[i + k] * x[i + k];
            a2[k] += v[i + k] * x2[i + k];
        }
    RowSums r{0, 0, 0};
    for (; i < w; ++i) {
        r.s0 += v[i];
        r.s1 += static_cast<double>(v[i]) * x[i];
        r.s2 += static_cast<double>(v[i]) * x2[i];
    }
    for (int k = 0; k < L; ++k) {
        r.s0 += a0[k];
        r.s1 += a1[k];
        r.s2 += a2[k];
    }
    return r;
}

}  // namespace alignd::imaging
