// twin-kb4: the digital twin's KB mirrors (4 DOFs) in process, every point a camera frame analysed
// by core imaging (docs/twin.md). Outputs flux (photons/s), sigma_x and sigma_y (um); the score is
// the noise-free log power density against the optimum recorded in twin/variant.cpp.
#include "bench/problems/twin_problem.h"

namespace alignd::bench {

std::unique_ptr<BenchProblem> make_twin_kb4() {
    return std::make_unique<TwinProblem>("kb4");
}

}  // namespace alignd::bench
