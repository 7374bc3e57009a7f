#include "core/acquisition/q_expected_improvement.h"

namespace alignd::acquisition {

double QExpectedImprovement::utility(double y, double, double* du_dy, double* du_dmu) const {
    const double imp = y - context().best_f;
    *du_dy = imp > 0.0 ? 1.0 : 0.0;
    *du_dmu = 0.0;
    return imp > 0.0 ? imp : 0.0;
}

}  // namespace alignd::acquisition
