// report.html for a run: SVG plots drawn by the project (fitness per evaluation with the best so
// far, each DOF's trajectory, the modelled fitness along each DOF through the best point with its
// uncertainty band, the validity map on the two most important DOFs), PNG beam images at the start
// and at the best point, the configuration and a summary table. Self-contained: images are data
// URIs, nothing is fetched.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "daemon/journal/journal.h"
#include "daemon/report/svg.h"

namespace alignd::daemon {

// What a model fitted on the run's samples says (daemon/report/model_view.cpp).
struct ModelView {
    struct Slice {
        int dof = 0;
        std::vector<double> x, mean, sd;  // x in EGU; mean and sd of the fitness
    };
    std::vector<Slice> slices;        // one per DOF, through the best point
    std::vector<double> importance;   // per DOF: 1 / lengthscale of the fitness model
    std::optional<int> map_a, map_b;  // the two most important DOFs
    svg::HeatMap validity;            // p(valid) over (map_a, map_b), others at the best point
    std::string note;                 // why something is missing, if it is
};

// The fitness model and validity map from the samples alone, so that `alignd report RUN`
// rebuilds the same report from the journal. Never throws for a numerical failure: the view then
// holds a note instead.
ModelView model_view(const RunInfo& run, const std::vector<Sample>& samples);

std::string render_report(const RunInfo& run, const std::vector<Sample>& samples,
                          const std::vector<BeamImage>& images, const std::vector<Event>& events,
                          const ModelView& model);

// Reads the run from the journal, renders and writes `html` (its folder is created).
void write_report(const Journal& journal, std::int64_t run_id, const std::filesystem::path& html);

}  // namespace alignd::daemon
