#include <catch2/catch.hpp>

#include "twin/radical_inverse.h"

using alignd::twin::radical_inverse;

TEST_CASE("radical_inverse mirrors the digits of the index behind the point (van der Corput)") {
    CHECK(radical_inverse(0, 2) == 0.0);
    CHECK(radical_inverse(1, 2) == 0.5);
    CHECK(radical_inverse(2, 2) == 0.25);
    CHECK(radical_inverse(3, 2) == 0.75);
    CHECK(radical_inverse(6, 2) == 0.375);                      // 110 -> 0.011
    CHECK(radical_inverse(5, 3) == Approx(2.0 / 3 + 1.0 / 9));  // 12 -> 0.21 in base 3
    for (unsigned i = 0; i < 1000; ++i) {
        const double r = radical_inverse(i, 7);
        CHECK((r >= 0.0 && r < 1.0));
    }
}
