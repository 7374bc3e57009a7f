// The binary Dirichlet classifier's probability of a valid reading, computed by Gauss-Hermite
// quadrature instead of the classifier's Monte-Carlo average, for use inside acquisition
// optimization where it is evaluated (with its gradient) thousands of times per ask().
//
// With two classes the class probability is a softmax of two independent Gaussians,
//   p(valid | x) = E[ sigmoid(f_v - f_o) ],  f_k ~ N(mu_k(x), s_k^2(x))  (Milios et al. 2018),
// and f_v - f_o ~ N(m, s^2) with m = mu_v - mu_o, s^2 = s_v^2 + s_o^2: a one-dimensional integral
// of a smooth function against a normal density. The classifier estimates it with 256 two-
// dimensional quasi-random samples; an n-point Gauss-Hermite rule integrates the same expectation
// exactly for polynomials of degree 2n - 1, so a few dozen nodes are more accurate than the
// samples at a fraction of the cost (the class GPs' marginal posteriors are shared either way).
#pragma once

#include <memory>

#include "core/classifier/dirichlet_classifier.h"
#include "core/model/model.h"

namespace alignd::acquisition {

class ValidityQuadrature : public ValidityModel {
public:
    // `classifier` must have two classes (throws InvalidInput otherwise); `valid_class` is the one
    // whose probability is returned. It is not owned and must outlive this object.
    ValidityQuadrature(const classifier::DirichletClassifier& classifier, int valid_class, int nodes = 32);
    int dim() const override { return classifier_.dim(); }
    Eigen::VectorXd probability_valid(const Eigen::MatrixXd& X,
                                      Eigen::MatrixXd* gradient = nullptr) const override;

private:
    const classifier::DirichletClassifier& classifier_;
    int valid_class_;
    Eigen::VectorXd nodes_, weights_;  // probabilists' Gauss-Hermite rule: E[g(Z)] ~ sum w_i g(z_i)
};

// Nodes and weights of the n-point Gauss-Hermite rule for the standard normal density
// (Golub-Welsch: eigenvalues of the Jacobi matrix of the probabilists' Hermite polynomials).
void gauss_hermite_normal(int n, Eigen::VectorXd& nodes, Eigen::VectorXd& weights);

}  // namespace alignd::acquisition
