// B8: the beamline-like composite function with m = 4 mirror pairs (d = 8), functions.md.
#include "bench/problems/beamline.h"

namespace alignd::bench {

std::unique_ptr<BenchProblem> make_b8(bool noisy) {
    return std::make_unique<BeamlineProblem>(4, noisy);
}

}  // namespace alignd::bench
