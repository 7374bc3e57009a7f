// Standard-normal densities and the numerically safe pieces of log expected improvement
// (Ament et al. 2023, "Unexpected improvements to expected improvement", Eq. 9).
#pragma once

namespace alignd::acquisition {

double normal_pdf(double z);      // phi(z)
double normal_cdf(double z);      // Phi(z)
double log_normal_cdf(double z);  // log Phi(z), finite down to z = -1e150
// Scaled complementary error function erfcx(x) = exp(x^2) erfc(x), for x >= 0.
double erfcx(double x);
// h(z) = phi(z) + z Phi(z), so that EI = sigma h((mu - f*) / sigma) (paper Sec. 4.1).
double ei_h(double z);
// log h(z), finite wherever h underflows (z very negative): Ament et al. Eq. 9.
double log_ei_h(double z);
// d log h / dz = Phi(z) / h(z), finite for all z.
double dlog_ei_h(double z);

// Smooth ReLU with fat (Cauchy) tails, log of tau * (softplus(x / tau) + 0.1 / (1 + (x / tau)^2)):
// its gradient decays polynomially, not exponentially, far below zero (Ament et al. Sec. 4.2).
double log_fatplus(double x, double tau, double* dlog_dx = nullptr);

}  // namespace alignd::acquisition
