// B4: the beamline-like composite function with m = 2 mirror pairs (d = 4), functions.md.
#include "bench/problems/beamline.h"

namespace alignd::bench {

std::unique_ptr<BenchProblem> make_b4(bool noisy) {
    return std::make_unique<BeamlineProblem>(2, noisy);
}

}  // namespace alignd::bench
