#include "core/acquisition/q_expected_mean.h"

namespace alignd::acquisition {

double QExpectedMean::utility(double y, double, double* du_dy, double* du_dmu) const {
    *du_dy = 1.0;
    *du_dmu = 0.0;
    return y;
}

}  // namespace alignd::acquisition
