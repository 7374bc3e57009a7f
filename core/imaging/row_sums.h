// Sums of v, v x and v x^2 over a row segment in one pass, for the window moments and the spot
// finder's runs. Eight float lanes (two SSE registers, Eigen's fixed-size packets: the compiler does
// not reassociate a float sum by itself), added in double at the end.
#pragma once

#include <Eigen/Core>

namespace alignd::imaging {

struct RowSums {
    double s0, s1, s2;
};

inline RowSums row_moments(const float* v, const float* x, const float* x2, int w) {
    using Lane = Eigen::Array<float, 8, 1>;
    using Map = Eigen::Map<const Lane, Eigen::Unaligned>;
    Lane a0 = Lane::Zero(), a1 = Lane::Zero(), a2 = Lane::Zero();
    int i = 0;
    for (; i + 8 <= w; i += 8) {
        const Map val(v + i);
        a0 += val;
        a1 += val * Map(x + i);
        a2 += val * Map(x2 + i);
    }
    RowSums r{a0.cast<double>().sum(), a1.cast<double>().sum(), a2.cast<double>().sum()};
    for (; i < w; ++i) {
        r.s0 += v[i];
        r.s1 += static_cast<double>(v[i]) * x[i];
        r.s2 += static_cast<double>(v[i]) * x2[i];
    }
    return r;
}

}  // namespace alignd::imaging
