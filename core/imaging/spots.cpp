#include "core/imaging/spots.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "core/imaging/row_sums.h"

namespace alignd::imaging {

void SpotFinder::size_ramps(int n) {
    if (static_cast<int>(ramp_.size()) >= n) return;
    const std::size_t old = ramp_.size();
    ramp_.resize(static_cast<std::size_t>(n));
    ramp2_.resize(static_cast<std::size_t>(n));
    for (std::size_t i = old; i < ramp_.size(); ++i) {
        ramp_[i] = static_cast<float>(i);
        ramp2_[i] = static_cast<float>(i * i);
    }
}

void SpotFinder::begin(int width) {
    size_ramps(width);
    // Room for a noisy frame's runs up front: growth after warm-up would be a per-frame allocation.
    if (runs_.capacity() < 4096) {
        runs_.reserve(4096);
        slot_.reserve(4096);
        spots_.reserve(4096);
    }
    runs_.clear();
    spots_.clear();
    prev_begin_ = prev_end_ = 0;
    prev_y_ = -2;
}

int SpotFinder::find(int i) {
    while (runs_[i].parent != i) {
        runs_[i].parent = runs_[runs_[i].parent].parent;  // path halving
        i = runs_[i].parent;
    }
    return i;
}

namespace {

// First index in [x, n) whose value is (above = true) or is not (above = false) above the
// threshold, n if none: eight at a time (two 4-lane compares, GCC vector extensions) while none of
// the eight qualifies. NaN is "not above" in both the lane and the scalar compare.
int scan(const float* row, int x, int n, float threshold, bool above) {
    typedef float F __attribute__((vector_size(16)));
    typedef int I __attribute__((vector_size(16)));
    const F t = {threshold, threshold, threshold, threshold};
    for (; x + 8 <= n; x += 8) {
        F a, b;
        std::memcpy(&a, row + x, sizeof a);
        std::memcpy(&b, row + x + 4, sizeof b);
        const I hit = above ? ((a > t) | (b > t)) : ~((a > t) & (b > t));
        std::uint64_t word[2];
        std::memcpy(word, &hit, sizeof word);
        if (word[0] | word[1]) break;
    }
    while (x < n && (row[x] > threshold) != above) ++x;
    return x;
}

// The largest value of row[x0, x1) (finite values: the same value as std::max_element), four
// lanes at a time: the scalar loop's one max per pixel was a dependency chain.
float run_max(const float* row, int x0, int x1) {
    typedef float F __attribute__((vector_size(16)));
    float best = row[x0];
    int x = x0;
    if (x1 - x0 >= 8) {
        F a, b;
        std::memcpy(&a, row + x, sizeof a);
        std::memcpy(&b, row + x + 4, sizeof b);
        for (x += 8; x + 8 <= x1; x += 8) {
            F c, d;
            std::memcpy(&c, row + x, sizeof c);
            std::memcpy(&d, row + x + 4, sizeof d);
            a = a < c ? c : a;
            b = b < d ? d : b;
        }
        a = a < b ? b : a;
        for (int k = 0; k < 4; ++k) best = std::max(best, a[k]);
    }
    for (; x < x1; ++x) best = std::max(best, row[x]);
    return best;
}

}  // namespace

void SpotFinder::add_row(int y, const float* row, int n, float threshold, int col0) {
    size_ramps(n);
    const int begin = static_cast<int>(runs_.size());
    int x = 0;
    while (x < n) {
        x = scan(row, x, n, threshold, true);
        if (x == n) break;
        const int x1 = scan(row, x, n, threshold, false);
        // Run sums in run-local coordinates i = x - x0 (small, exact in float), shifted in double:
        // sum w x = x0 S0 + S1, sum w x^2 = x0^2 S0 + 2 x0 S1 + S2.
        const RowSums rs = row_moments(row + x, ramp_.data(), ramp2_.data(), x1 - x);
        const double x0 = col0 + x;
        Run r{y,
              col0 + x,
              col0 + x1 - 1,
              begin,
              rs.s0,
              x0 * rs.s0 + rs.s1,
              x0 * x0 * rs.s0 + 2 * x0 * rs.s1 + rs.s2,
              run_max(row, x, x1)};
        r.parent = static_cast<int>(runs_.size());
        runs_.push_back(r);
        x = x1;
    }
    const int end = static_cast<int>(runs_.size());
    // Union with the runs of the row above that touch (8-connectivity: overlap after widening by 1).
    if (prev_y_ == y - 1) {
        int j = prev_begin_;
        for (int i = begin; i < end; ++i) {
            while (j < prev_end_ && runs_[j].x1 < runs_[i].x0 - 1) ++j;
            for (int k = j; k < prev_end_ && runs_[k].x0 <= runs_[i].x1 + 1; ++k) {
                const int a = find(i), b = find(k);
                if (a != b) runs_[std::max(a, b)].parent = std::min(a, b);
            }
        }
    }
    prev_begin_ = begin;
    prev_end_ = end;
    prev_y_ = y;
}

std::span<const Spot> SpotFinder::finish() {
    spots_.clear();
    if (slot_.capacity() < runs_.size()) slot_.reserve(2 * runs_.size());
    if (spots_.capacity() < runs_.size()) spots_.reserve(2 * runs_.size());
    slot_.assign(runs_.size(), -1);
    for (int i = 0; i < static_cast<int>(runs_.size()); ++i) {
        const int root = find(i);
        if (slot_[root] < 0) {
            slot_[root] = static_cast<int>(spots_.size());
            Spot s;
            s.x0 = runs_[i].x0;
            s.x1 = runs_[i].x1;
            s.y0 = s.y1 = runs_[i].y;
            spots_.push_back(s);
        }
        Spot& s = spots_[slot_[root]];
        const Run& r = runs_[i];
        const double yd = r.y;
        s.pixels += r.x1 - r.x0 + 1;
        s.s0 += r.s0;
        s.sx += r.s1;
        s.sy += yd * r.s0;
        s.sxx += r.s2;
        s.syy += yd * yd * r.s0;
        s.sxy += yd * r.s1;
        s.peak = std::max(s.peak, r.peak);
        s.x0 = std::min(s.x0, r.x0);
        s.x1 = std::max(s.x1, r.x1);
        s.y0 = std::min(s.y0, r.y);
        s.y1 = std::max(s.y1, r.y);
    }
    return spots_;
}

}  // namespace alignd::imaging
