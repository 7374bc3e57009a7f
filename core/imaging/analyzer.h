// Beam image analysis: Analyzer::analyze(frame) -> BeamStats. The Analyzer owns its working
// buffers, so after the first frame of a given size it allocates nothing per frame (the daemon
// keeps one per camera). Conventions (pixel centres at integer coordinates, full-frame
// coordinates, NDPluginStats compatibility) are in docs/imaging.md.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "core/imaging/image.h"
#include "core/imaging/options.h"

namespace alignd::imaging {

struct QualityLabel {
    Label kind = Label::no_beam;
    LabelEffect effect = LabelEffect::invalid;
    bool fired = false;
    char reason[200] = {};  // a sentence for the operator, empty when not fired
    std::string_view text() const { return reason; }
};

// Half-open rectangle [x0, x1) x [y0, y1) in full-frame pixel coordinates.
struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
};

struct BeamStats {
    // False when any fired label has effect `invalid`.
    bool valid = false;

    // Background-subtracted sum over the integration window (counts; for a dark-subtracted
    // frame, counts above dark).
    double flux = 0;
    double peak = 0;  // largest background-subtracted pixel after bad-pixel rejection
    int peak_x = 0, peak_y = 0;

    // First and second moments over the integration window (pixels, full-frame coordinates).
    double centroid_x = 0, centroid_y = 0;
    double sigma_x = 0, sigma_y = 0;
    double covariance_xy = 0;  // <(x - cx)(y - cy)>, px^2
    double sigma_xy = 0;       // covariance_xy / (sigma_x sigma_y): NDPluginStats' SigmaXY

    // Gaussian + constant fit of each projection over the window (pixels); NaN when the fit failed.
    // For a small spot (both sigmas <= fit_2d_max_sigma) the 2-D Gaussian fit's marginal sigmas and
    // centre instead, when it converged (fit_2d true).
    double fit_sigma_x = 0, fit_sigma_y = 0;
    double fit_centroid_x = 0, fit_centroid_y = 0;
    bool fit_ok = false;
    bool fit_2d = false;

    double background = 0;  // background level at the ROI centre (counts)
    double noise = 0;       // background noise per pixel (counts, robust)
    double snr = 0;         // peak / noise

    int beam_pixels = 0;       // pixels above threshold in the main spot
    int spots = 0;             // connected components that count as spots
    int rejected_pixels = 0;   // hot and dead pixels replaced by their 3x3 median
    int saturated_pixels = 0;  // kept pixels at or above the saturation level
    int window_iterations = 0;
    Rect window;  // the final integration window
    Rect roi;     // the ROI analysed

    std::array<QualityLabel, kLabelCount> labels{};

    const QualityLabel& label(Label l) const { return labels[static_cast<int>(l)]; }
    bool has(Label l) const { return label(l).fired; }
    // Reasons of every fired label, "; "-joined (allocates: for logs, not the per-frame path).
    std::string reasons() const;
};

class Analyzer {
public:
    explicit Analyzer(AnalysisOptions options = {});
    ~Analyzer();
    Analyzer(Analyzer&&) noexcept;
    Analyzer& operator=(Analyzer&&) noexcept;
    Analyzer(const Analyzer&) = delete;
    Analyzer& operator=(const Analyzer&) = delete;

    // Validates and replaces the options (throws InvalidInput).
    void set_options(const AnalysisOptions& options);
    const AnalysisOptions& options() const;

    // A dark frame (mono, full frame size) subtracted from every following frame before anything
    // else; copied. Throws InvalidInput when a later frame's size differs.
    void set_dark_frame(const ImageView& dark);
    void clear_dark_frame();
    bool has_dark_frame() const;

    // Throws InvalidInput for a null, empty or inconsistent view, or an ROI outside the frame.
    BeamStats analyze(const ImageView& frame);

    // The per-pixel kernels: `best` (default) picks the widest instruction set this CPU has (AVX2
    // on x86-64) once, at construction; `portable` forces the build's baseline code. Both give
    // identical results (tested); the switch exists for those tests and for comparing speed.
    enum class Kernels { best, portable };
    void set_kernels(Kernels kernels);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// One-shot convenience (allocates its buffers each call).
BeamStats analyze(const ImageView& frame, const AnalysisOptions& options = {});

}  // namespace alignd::imaging
