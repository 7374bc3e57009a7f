// twin-tes8: the digital twin's toroid and KB mirrors (8 DOFs, the paper's simulated TES case)
// in process, frames analysed by core imaging; see twin_kb4.cpp.
#include "bench/problems/twin_problem.h"

namespace alignd::bench {

std::unique_ptr<BenchProblem> make_twin_tes8() {
    return std::make_unique<TwinProblem>("tes8");
}

}  // namespace alignd::bench
