// The van der Corput radical inverse: `index` written in `base`, digits mirrored behind the point,
// a number in [0, 1). One coordinate of the Halton sequence; the twin's deterministic, evenly spread
// ray bundle (bases 2, 3, 5, 7) and the optimum search's starting points (one prime per DOF).
#pragma once

namespace alignd::twin {

double radical_inverse(unsigned index, unsigned base);

}  // namespace alignd::twin
