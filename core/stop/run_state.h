// What the convergence rules look at: a summary of the run the agent keeps up to date. Each rule
// lives in its own file and returns a one-line reason when it fires, nothing otherwise.
#pragma once

#include <string>
#include <vector>

namespace alignd::stop {

struct RunState {
    int evaluations = 0;     // observations told
    double elapsed_s = 0.0;  // since the run started
    // Best observed fitness at the end of each optimization batch (after the initial design), with
    // element 0 the best at the end of the initial design. Empty before optimization starts.
    std::vector<double> best_after_batch;
    // Per optimization ask: max analytic EI of the fitness over the batch divided by the fitness
    // noise standard deviation.
    std::vector<double> ei_over_noise;
};

}  // namespace alignd::stop
