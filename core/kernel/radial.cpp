#include "core/kernel/radial.h"

#include <cmath>

#include "core/error.h"

namespace alignd::kernel {

namespace {
const double kSqrt3 = std::sqrt(3.0);
const double kSqrt5 = std::sqrt(5.0);
}  // namespace

Radial radial_from_string(std::string_view name) {
    if (name == "matern12") return Radial::matern12;
    if (name == "matern32") return Radial::matern32;
    if (name == "matern52") return Radial::matern52;
    if (name == "rbf" || name == "se") return Radial::rbf;
    throw InvalidInput("unknown kernel radial function '" + std::string(name) +
                       "' (expected matern12, matern32, matern52 or rbf)");
}

std::string to_string(Radial radial) {
    switch (radial) {
        case Radial::matern12:
            return "matern12";
        case Radial::matern32:
            return "matern32";
        case Radial::matern52:
            return "matern52";
        case Radial::rbf:
            return "rbf";
    }
    return "?";
}

// Matern functions for nu = p + 1/2 with the lengthscale folded into T (Eq. 14 of Morris et al.
// normalized to f(0) = 1; Rasmussen and Williams Eq. 4.16-4.17).
double radial_value(Radial radial, double r) {
    switch (radial) {
        case Radial::matern12:
            return std::exp(-r);
        case Radial::matern32:
            return (1.0 + kSqrt3 * r) * std::exp(-kSqrt3 * r);
        case Radial::matern52:
            return (1.0 + kSqrt5 * r + 5.0 / 3.0 * r * r) * std::exp(-kSqrt5 * r);
        case Radial::rbf:
            return std::exp(-0.5 * r * r);
    }
    return 0.0;
}

double radial_dvalue_over_r(Radial radial, double r) {
    switch (radial) {
        case Radial::matern12:
            return r > 0.0 ? -std::exp(-r) / r : 0.0;
        case Radial::matern32:
            return -3.0 * std::exp(-kSqrt3 * r);
        case Radial::matern52:
            return -5.0 / 3.0 * (1.0 + kSqrt5 * r) * std::exp(-kSqrt5 * r);
        case Radial::rbf:
            return -std::exp(-0.5 * r * r);
    }
    return 0.0;
}

}  // namespace alignd::kernel
