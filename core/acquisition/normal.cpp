#include "core/acquisition/normal.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace alignd::acquisition {

namespace {
constexpr double kInvSqrt2Pi = 0.3989422804014327;
constexpr double kLogSqrt2Pi = 0.9189385332046728;  // log(sqrt(2 pi))
constexpr double kSqrtHalfPi = 1.2533141373155003;  // sqrt(pi / 2)

// log(1 - exp(a)) for a < 0 (Maechler 2012): the two branches avoid cancellation.
double log1mexp(double a) {
    return a > -std::numbers::ln2 ? std::log(-std::expm1(a)) : std::log1p(-std::exp(a));
}
}  // namespace

double normal_pdf(double z) {
    return kInvSqrt2Pi * std::exp(-0.5 * z * z);
}

double normal_cdf(double z) {
    return 0.5 * std::erfc(-z / std::numbers::sqrt2);
}

double erfcx(double x) {
    if (x < 5.0) return std::exp(x * x) * std::erfc(x);
    // Continued fraction (Lentz): erfc(x) exp(x^2) = (1/sqrt(pi)) / (x + (1/2)/(x + 1/(x + (3/2)/(x +
    // ...)))).
    const double tiny = 1e-300;
    double f = x, c = x, d = 0.0;
    for (int k = 1; k < 200; ++k) {
        const double a = 0.5 * k;
        d = x + a * d;
        d = std::abs(d) < tiny ? tiny : d;
        c = x + a / c;
        c = std::abs(c) < tiny ? tiny : c;
        d = 1.0 / d;
        const double delta = c * d;
        f *= delta;
        if (std::abs(delta - 1.0) < 1e-16) break;
    }
    return 1.0 / (std::sqrt(std::numbers::pi) * f);
}

double log_normal_cdf(double z) {
    if (z > -5.0) return std::log(normal_cdf(z));
    // Phi(z) = erfcx(-z / sqrt 2) exp(-z^2 / 2) / 2
    return std::log(0.5 * erfcx(-z / std::numbers::sqrt2)) - 0.5 * z * z;
}

double ei_h(double z) {
    return normal_pdf(z) + z * normal_cdf(z);
}

namespace {
// The bracket b(|z|) = 1 - |z| sqrt(pi/2) erfcx(|z| / sqrt 2) of h(z) = phi(z) b(|z|) for z < 0, as
// its logarithm; beyond |z| = 40 from its asymptotic series 1/z^2 - 3/z^4 + 15/z^6 - 105/z^8 + 945/z^10
// (truncation error below 1e-12 relative), where the subtraction would cancel.
double log_bracket(double az) {
    if (az < 40.0) return log1mexp(std::log(az * kSqrtHalfPi * erfcx(az / std::numbers::sqrt2)));
    const double u = 1.0 / (az * az);
    return std::log(u) + std::log1p(u * (-3.0 + u * (15.0 + u * (-105.0 + u * 945.0))));
}
}  // namespace

double log_ei_h(double z) {
    if (z > -1.0) return std::log(ei_h(z));
    return -0.5 * z * z - kLogSqrt2Pi + log_bracket(-z);
}

double dlog_ei_h(double z) {
    if (z > -1.0) return normal_cdf(z) / ei_h(z);
    // Phi(z) / h(z) with the common factor exp(-z^2 / 2) cancelled analytically:
    // Phi(z) = erfcx(|z| / sqrt 2) exp(-z^2/2) / 2, h(z) = exp(-z^2/2) b(|z|) / sqrt(2 pi).
    const double az = -z;
    return std::exp(std::log(0.5 * erfcx(az / std::numbers::sqrt2)) + kLogSqrt2Pi - log_bracket(az));
}

double log_fatplus(double x, double tau, double* dlog_dx) {
    constexpr double alpha = 0.1;
    const double t = x / tau;
    // softplus(t) = max(t, 0) + log1p(e) and its derivative sigmoid(t), with e = exp(-|t|) <= 1
    // (no overflow). Below -700 e is exactly 0 in double precision; setting it directly skips
    // libm's slow underflow path, which qLogEI hits for most samples far below the incumbent.
    const double e = std::abs(t) > 700.0 ? 0.0 : std::exp(-std::abs(t));
    const double sp = std::max(t, 0.0) + std::log1p(e);
    const double sg = t >= 0.0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
    const double cauchy = 1.0 / (1.0 + t * t);
    const double g = sp + alpha * cauchy;  // > 0 for every t
    if (dlog_dx) *dlog_dx = (sg - 2.0 * alpha * t * cauchy * cauchy) / (g * tau);
    return std::log(tau) + std::log(g);
}

}  // namespace alignd::acquisition
