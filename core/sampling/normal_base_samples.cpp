#include "core/sampling/normal_base_samples.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/sampling/sobol.h"

namespace alignd::sampling {

double inverse_normal_cdf(double p) {
    // Wichura (1988), Algorithm AS 241 PPND16: rational approximations in three regions.
    if (!(p >= 0.0 && p <= 1.0)) return std::numeric_limits<double>::quiet_NaN();
    if (p == 0.0) return -std::numeric_limits<double>::infinity();
    if (p == 1.0) return std::numeric_limits<double>::infinity();
    const double q = p - 0.5;
    if (std::fabs(q) <= 0.425) {
        const double r = 0.180625 - q * q;
        return q *
               (((((((2.5090809287301226727e+3 * r + 3.3430575583588128105e+4) * r +
                     6.7265770927008700853e+4) *
                        r +
                    4.5921953931549871457e+4) *
                       r +
                   1.3731693765509461125e+4) *
                      r +
                  1.9715909503065514427e+3) *
                     r +
                 1.3314166789178437745e+2) *
                    r +
                3.3871328727963666080e+0) /
               (((((((5.2264952788528545610e+3 * r + 2.8729085735721942674e+4) * r +
                     3.9307895800092710610e+4) *
                        r +
                    2.1213794301586595867e+4) *
                       r +
                   5.3941960214247511077e+3) *
                      r +
                  6.8718700749205790830e+2) *
                     r +
                 4.2313330701600911252e+1) *
                    r +
                1.0);
    }
    double r = std::sqrt(-std::log(q < 0.0 ? p : 1.0 - p));
    double value;
    if (r <= 5.0) {
        r -= 1.6;
        value = (((((((7.74545014278341407640e-4 * r + 2.27238449892691845833e-2) * r +
                      2.41780725177450611770e-1) *
                         r +
                     1.27045825245236838258e+0) *
                        r +
                    3.64784832476320460504e+0) *
                       r +
                   5.76949722146069140550e+0) *
                      r +
                  4.63033784615654529590e+0) *
                     r +
                 1.42343711074968357734e+0) /
                (((((((1.05075007164441684324e-9 * r + 5.47593808499534494600e-4) * r +
                      1.51986665636164571966e-2) *
                         r +
                     1.48103976427480074590e-1) *
                        r +
                    6.89767334985100004550e-1) *
                       r +
                   1.67638483018380384940e+0) *
                      r +
                  2.05319162663775882187e+0) *
                     r +
                 1.0);
    } else {
        r -= 5.0;
        value = (((((((2.01033439929228813265e-7 * r + 2.71155556874348757815e-5) * r +
                      1.24266094738807843860e-3) *
                         r +
                     2.65321895265761230930e-2) *
                        r +
                    2.96560571828504891230e-1) *
                       r +
                   1.78482653991729133580e+0) *
                      r +
                  5.46378491116411436990e+0) *
                     r +
                 6.65790464350110377720e+0) /
                (((((((2.04426310338993978564e-15 * r + 1.42151175831644588870e-7) * r +
                      1.84631831751005468180e-5) *
                         r +
                     7.86869131145613259100e-4) *
                        r +
                    1.48753612908506148525e-2) *
                       r +
                   1.36929880922735805310e-1) *
                      r +
                  5.99832206555887937690e-1) *
                     r +
                 1.0);
    }
    return q < 0.0 ? -value : value;
}

Eigen::MatrixXd normal_base_samples(int num_samples, int dim, std::uint64_t seed) {
    if (num_samples < 1)
        throw InvalidInput("normal base samples: need at least one sample, got " +
                           std::to_string(num_samples));
    Eigen::MatrixXd u = sobol(num_samples, dim, seed, true);
    // Scrambled points are never exactly 0, but a 32-bit grid point can be; keep Phi^-1 finite.
    const double eps = 0.5 / 4294967296.0;
    return u.unaryExpr([eps](double v) { return inverse_normal_cdf(std::clamp(v, eps, 1.0 - eps)); });
}

double centered_l2_discrepancy(const Eigen::MatrixXd& points) {
    // Hickernell (1998) Eq. 3.7, squared.
    const Eigen::Index n = points.rows(), d = points.cols();
    if (n == 0) throw InvalidInput("centered L2 discrepancy of an empty point set");
    const Eigen::ArrayXXd a = (points.array() - 0.5).abs();
    double s1 = 0.0, s2 = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
        double prod = 1.0;
        for (Eigen::Index k = 0; k < d; ++k) prod *= 1.0 + 0.5 * a(i, k) - 0.5 * a(i, k) * a(i, k);
        s1 += prod;
        for (Eigen::Index j = 0; j < n; ++j) {
            double p2 = 1.0;
            for (Eigen::Index k = 0; k < d; ++k)
                p2 *= 1.0 + 0.5 * a(i, k) + 0.5 * a(j, k) - 0.5 * std::fabs(points(i, k) - points(j, k));
            s2 += p2;
        }
    }
    const double nn = static_cast<double>(n);
    return std::pow(13.0 / 12.0, static_cast<double>(d)) - 2.0 / nn * s1 + s2 / (nn * nn);
}

}  // namespace alignd::sampling
