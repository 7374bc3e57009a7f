// Every setting of the beam image analysis, with its default. The names of the fields are the keys
// of the YAML image-analysis section and of `alignd analyze --key value` (docs/imaging.md), and
// set_option() is the one place that maps a key to a field, so the two cannot drift apart.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace alignd::imaging {

enum class BackgroundMethod {
    none,        // the frame is already background-free (or a dark frame did the job)
    border,      // median and MAD of a strip of `border_width` pixels around the ROI
    percentile,  // low quantiles of the ROI, for beams that fill the border
};

enum class ThresholdMethod {
    none,           // every pixel of the ROI is a beam pixel
    noise,          // pixel > threshold_k x background noise
    peak_fraction,  // pixel > threshold_fraction x peak
};

// The quality labels, in the order BeamStats::labels holds them.
enum class Label { saturated, clipped, multiple_spots, no_beam, too_few_pixels };
inline constexpr int kLabelCount = 5;

// What a fired label does to the frame.
enum class LabelEffect {
    invalid,  // the frame is invalid for the objectives; the label goes to the validity classifier
    warn,     // the label is reported, the frame stays valid
    ignore,   // the label is neither evaluated nor reported
};

struct Roi {
    int x = 0, y = 0;
    int width = 0, height = 0;  // 0: to the frame's edge
};

struct AnalysisOptions {
    // Hot and dead pixels: with r = p - median3x3(p), sigma_r = 1.4826 MAD of r over the frame and
    // s = |median3x3(p) - background|, a pixel is replaced by median3x3(p) when |r| > bad_pixel_k
    // sigma_r and either r > bad_pixel_contrast s (hot) or -r > bad_pixel_contrast s / 2 (dead).
    // The contrast test keeps the true peak of a sharp spot untouched: a sampled Gaussian of
    // sigma >= 1.5 px has no pixel more than 0.56 s above its neighbourhood median.
    bool reject_bad_pixels = true;
    double bad_pixel_k = 6.0;
    double bad_pixel_contrast = 1.0;

    BackgroundMethod background = BackgroundMethod::border;
    int border_width = 8;                 // pixels, on each side of the ROI
    bool background_plane = true;         // border only: fit a plane (gradient) from the four strips
    double background_percentile = 20.0;  // percent; the level is corrected for the noise quantile

    Roi roi;

    ThresholdMethod threshold = ThresholdMethod::noise;
    double threshold_k = 5.0;
    double threshold_fraction = 0.1;
    // When true, moments and flux use only pixels above the threshold (NDPluginStats'
    // CentroidThreshold behaviour); the default keeps every pixel of the integration window,
    // which is unbiased for background-subtracted frames.
    bool threshold_moments = false;

    // ISO 11146-3 iterative integration window: a rectangle centred on the centroid whose sides are
    // window_widths beam widths d = 4 sigma, recomputed until the moments settle.
    bool window = true;
    double window_widths = 3.0;
    int window_max_iterations = 20;

    bool gaussian_fit = true;  // Gaussian + pedestal fit of the x and y projections
    // Spots whose projection-fit sigmas are both at most this (px) are refitted by a 2-D Gaussian
    // (+ pedestal, full covariance) over +-4 sigma, which then gives fit_sigma and fit_centroid:
    // at SNR 10 it is ~30 % more precise for small spots (docs/imaging.md). 0: never; at most 50.
    double fit_2d_max_sigma = 6.0;

    // Quality labels.
    // Raw counts at which a pixel is saturated; 0: the pixel type's full scale (none for floats).
    double saturation_level = 0.0;
    // saturated fires when more than this fraction of the pixels above threshold is saturated
    // (hot pixels that rejection replaced do not count).
    double saturated_fraction = 0.001;
    // clipped fires when a spot's pixel above threshold is within this many pixels of the ROI edge.
    int clip_margin = 0;
    // A connected component above threshold with fewer pixels is noise, not a spot.
    int min_spot_pixels = 4;
    // A second spot counts when its flux is at least this fraction of the main spot's.
    double spot_min_fraction = 0.02;
    // no_beam fires when peak / noise is below this.
    double min_snr = 8.0;
    // too_few_pixels fires when the main spot has fewer pixels above threshold.
    int min_beam_pixels = 8;

    std::array<LabelEffect, kLabelCount> effect{LabelEffect::invalid, LabelEffect::invalid,
                                                LabelEffect::invalid, LabelEffect::invalid,
                                                LabelEffect::invalid};
    LabelEffect& on(Label l) { return effect[static_cast<int>(l)]; }
    LabelEffect on(Label l) const { return effect[static_cast<int>(l)]; }
};

std::string_view to_string(Label l);        // "saturated", "clipped", "multiple_spots", ...
std::string_view to_string(LabelEffect e);  // "invalid", "warn", "ignore"
std::string_view to_string(BackgroundMethod m);
std::string_view to_string(ThresholdMethod m);

// Sets one option from its textual value: key is a field name above ("bad_pixel_k"; a dash may
// stand for an underscore), "roi" takes "x,y,width,height", each label's effect is "on_<label>"
// ("on_multiple_spots": "warn"). Booleans: true/false/yes/no/on/off/1/0. Throws InvalidInput naming
// the key and the accepted values.
void set_option(AnalysisOptions& options, std::string_view key, std::string_view value);

// Every key set_option() accepts, in documentation order.
const std::vector<std::string_view>& option_keys();

// Throws InvalidInput naming the first option out of its range (negative k, percentile outside
// (0, 50], ...).
void validate(const AnalysisOptions& options);

}  // namespace alignd::imaging
