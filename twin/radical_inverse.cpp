#include "twin/radical_inverse.h"

namespace alignd::twin {

double radical_inverse(unsigned index, unsigned base) {
    double inv = 1.0 / base, f = inv, r = 0.0;
    while (index > 0) {
        r += f * (index % base);
        index /= base;
        f *= inv;
    }
    return r;
}

}  // namespace alignd::twin
