// Two-dimensional Gaussian fit of a small spot with a flat pedestal:
//   m(x, y) = pedestal + amplitude exp(-(a dx^2 + 2 b dx dy + c dy^2) / 2),  dx = x - cx, dy = y - cy,
// [a b; b c] the inverse covariance, by Levenberg-Marquardt on unweighted least squares over a
// window of pixels. For a spot of a few pixels the projections' fits lose about 30 % in sigma to
// noise they sum in from the band (docs/imaging.md: the projections stay ~1.4x, this fit ~1.03x
// the Cramer-Rao bound at SNR 10).
#pragma once

#include <span>

namespace alignd::imaging {

struct Gaussian2dFit {
    double pedestal = 0, amplitude = 0, center_x = 0, center_y = 0;
    double vxx = 0, vyy = 0, vxy = 0;  // covariance of the Gaussian, px^2
    int iterations = 0;
    bool ok = false;  // converged, amplitude > 0, covariance positive definite, centre inside
};

// values[j * w + i] is the pixel at (x0 + i, y0 + j). The start: centre and marginal sigmas (from
// the projections' fits, correlation 0) and the amplitude; the pedestal starts at 0. `scratch`, when
// it holds 2 w h doubles, keeps the Gaussian factors of the accepted point for the next Jacobian
// (the same values; the fit allocates nothing either way).
Gaussian2dFit fit_gaussian_2d(std::span<const float> values, int w, int h, double x0, double y0,
                              double center_x, double center_y, double sigma_x, double sigma_y,
                              double amplitude, std::span<double> scratch = {});

}  // namespace alignd::imaging
