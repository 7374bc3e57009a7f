// Robust statistics on samples the caller owns (reordered in place, never allocated here): the
// background and noise estimates of the image analysis.
#pragma once

#include <span>

namespace alignd::imaging::robust {

// The q-quantile (0 <= q <= 1) of the samples (NaN-free). Integer-valued camera data has
// ties, so the quantile is interpolated inside the run of equal values as if each integer stood for
// the unit interval around it (mid-rank); for tie-free data it is the order statistic.
double quantile(std::span<const float> samples, double q);

inline double median(std::span<const float> samples) {
    return quantile(samples, 0.5);
}

// 1.4826 x the median absolute deviation from `center` (the standard deviation for Gaussian data);
// overwrites the samples with their absolute deviations.
double mad_sigma(std::span<float> samples, double center);

// Mean of the samples within k sigma of a centre, re-centred `iterations` times: robust to the
// stray outlier like the median, but without the median's bias on skewed (Poisson) noise, which at
// 0.3 counts would already move a second moment by percents. Does not reorder.
double clipped_mean(std::span<const float> samples, double center, double sigma, double k = 3,
                    int iterations = 3);

}  // namespace alignd::imaging::robust
