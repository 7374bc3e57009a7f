// Gaussian fit of a beam projection with a flat pedestal:
//   m(x) = pedestal + amplitude * exp(-(x - center)^2 / (2 sigma^2)),
// by Levenberg-Marquardt on unweighted least squares. The pedestal absorbs a background the
// subtraction missed, which would otherwise inflate every moment (ISO 11146-3 Sec. 3.4 discusses
// the same sensitivity of second moments to a residual offset).
#pragma once

#include <span>

namespace alignd::imaging {

struct ProfileFit {
    double pedestal = 0, amplitude = 0, center = 0, sigma = 0;
    int iterations = 0;
    bool ok = false;  // converged, amplitude > 0, sigma > 0 and the centre inside the samples
};

// values[i] is the projection at coordinate x0 + i. `guess` provides the starting centre and sigma
// (from the moments); pedestal and amplitude start from the data.
ProfileFit fit_gaussian_profile(std::span<const double> values, double x0, double center_guess,
                                double sigma_guess);

}  // namespace alignd::imaging
