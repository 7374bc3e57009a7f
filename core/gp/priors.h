// Priors on the log-hyperparameters. The penalized objective log p(y | theta) + log p(theta) is what
// the fit maximizes, so that 8 points in 8 dimensions still give a sane model.
#pragma once

namespace alignd::gp {

// log v ~ Normal(loc, scale^2), i.e. v log-normal. The log-density is taken in the log variable
// (the optimizer's coordinate), so its mode is v = exp(loc).
struct LogNormalPrior {
    double loc = 0.0;
    double scale = 1.0;
};

struct Priors {
    bool enabled = true;
    // Lengthscales (1 / D_ii) in the normalized domain [0,1]^d: median e^-1 = 0.37 of the search
    // range, 95 % between 0.03 and 4.3. A beamline's 4 to 10 DOFs are a low-dimensional problem, and
    // there the dimension-scaled prior of Hvarfner et al. 2024 (median 10 at d = 6, built for tens
    // of dimensions) let a dozen points switch most DOFs off, a trap that warm-started refits never
    // leave. A tighter prior (scale 0.75) gains more on Hartmann-6 but keeps a DOF that an output
    // does not depend on (a mirror's pitch for the other plane's spot size) from being switched
    // off, which cost the twins' alignments. Measured: docs/gp.md.
    LogNormalPrior lengthscale{-1.0, 1.25};
    // Outputscale a^2 in standardized output units: median 1.
    LogNormalPrior outputscale{0.0, 1.0};
    // Noise variance in standardized output units: median exp(-4) = 0.018 (BoTorch's LogNormal(-4, 1)).
    LogNormalPrior noise{-4.0, 1.0};
    // Skew entries S_ij ~ Normal(0, skew_scale^2): rotations are allowed but not free.
    double skew_scale = 1.0;
    // Constant mean (standardized units) ~ Normal(0, mean_scale^2).
    double mean_scale = 1.0;
};

}  // namespace alignd::gp
