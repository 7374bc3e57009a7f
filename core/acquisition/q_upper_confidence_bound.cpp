#include "core/acquisition/q_upper_confidence_bound.h"

#include <cmath>
#include <numbers>

namespace alignd::acquisition {

double QUpperConfidenceBound::utility(double y, double mu, double* du_dy, double* du_dmu) const {
    // E|y - mu| = sigma sqrt(2 / pi), so the factor sqrt(beta pi / 2) makes qUCB(q=1) = mu + sqrt(beta)
    // sigma.
    const double c = std::sqrt(context().beta * std::numbers::pi / 2.0);
    const double dev = y - mu;
    const double sgn = dev > 0.0 ? 1.0 : (dev < 0.0 ? -1.0 : 0.0);
    *du_dy = c * sgn;
    *du_dmu = 1.0 - c * sgn;
    return mu + c * std::abs(dev);
}

}  // namespace alignd::acquisition
