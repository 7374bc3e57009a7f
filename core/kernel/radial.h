// Stationary radial functions f(r) of the transformed distance r = |T (x - x')| (Eq. 13-14 of
// Morris et al. 2024; Rasmussen and Williams Eq. 4.14-4.17 with the lengthscale folded into T).
#pragma once

#include <string>
#include <string_view>

namespace alignd::kernel {

enum class Radial { matern12, matern32, matern52, rbf };

// "matern12", "matern32", "matern52", "rbf" (also "se"). Throws InvalidInput on anything else.
Radial radial_from_string(std::string_view name);
std::string to_string(Radial radial);

// f(r), normalized so that f(0) = 1.
double radial_value(Radial radial, double r);
// f'(r) / r, the factor every gradient needs (d f / d z = f'(r)/r * z for r = |z|). Finite at r = 0
// for Matern 3/2, 5/2 and RBF; for Matern 1/2 (not differentiable at 0) it is defined as 0 there.
double radial_dvalue_over_r(Radial radial, double r);

}  // namespace alignd::kernel
