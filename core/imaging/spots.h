// Connected components of the pixels above threshold (8-connectivity), found row by row from runs
// with a union-find, so a frame is labelled in the same pass that produces it and only the runs
// are stored. Buffers are kept between frames.
#pragma once

#include <span>
#include <vector>

namespace alignd::imaging {

struct Spot {
    int pixels = 0;
    // Sums of w, w x, w y, w x^2, w y^2, w x y over the component (ROI-local coordinates).
    double s0 = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    float peak = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive bounding box
};

class SpotFinder {
public:
    // Starts a frame whose rows have up to `width` columns (sizes the buffers up front).
    void begin(int width = 0);
    // Row y (rows come in increasing order, each once) of n background-subtracted values, those of
    // columns x0 .. x0 + n - 1 (the caller may leave out columns that cannot be above threshold).
    void add_row(int y, const float* row, int n, float threshold, int x0 = 0);
    // The components, in no particular order; valid until the next begin().
    std::span<const Spot> finish();

private:
    struct Run {
        int y, x0, x1;  // inclusive
        int parent;
        double s0, s1, s2;
        float peak;
    };
    int find(int i);
    void size_ramps(int n);
    std::vector<Run> runs_;
    std::vector<int> slot_;
    std::vector<Spot> spots_;
    std::vector<float> ramp_, ramp2_;  // i and i^2, i = 0..n-1, for the run sums
    int prev_begin_ = 0, prev_end_ = 0, prev_y_ = -2;
};

}  // namespace alignd::imaging
