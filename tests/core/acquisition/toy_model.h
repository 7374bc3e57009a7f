// Test doubles of the Model / ValidityModel contract with closed-form posteriors, so acquisition
// values and gradients can be checked without a GP:
//   mu(x) = a . sin(x) + c,  Sigma(x, x') = v(x) v(x') exp(-|x - x'|^2 / (2 l^2)),  v(x) = s0 + s1 sum
//   cos(x).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "core/model/model.h"

namespace alignd::test {

class ToyModel : public Model {
public:
    explicit ToyModel(int d, double c = 0.0, double s0 = 0.4, double s1 = 0.1, double l = 0.3)
        : d_(d), c_(c), s0_(s0), s1_(s1), l_(l), a_(Eigen::VectorXd::LinSpaced(d, 1.0, 0.5)) {}
    int dim() const override { return d_; }
    int num_observations() const override { return 10; }
    double noise_variance() const override { return 1e-4; }

    Posterior posterior(const Eigen::MatrixXd& X, bool with_gradient = false) const override {
        const auto q = X.rows();
        Posterior p;
        p.mean.resize(q);
        Eigen::VectorXd v(q);
        for (Eigen::Index i = 0; i < q; ++i) {
            p.mean(i) = a_.dot(X.row(i).array().sin().matrix().transpose()) + c_;
            v(i) = s0_ + s1_ * X.row(i).array().cos().sum();
        }
        Eigen::MatrixXd K(q, q);
        for (Eigen::Index i = 0; i < q; ++i)
            for (Eigen::Index k = 0; k < q; ++k)
                K(i, k) = std::exp(-(X.row(i) - X.row(k)).squaredNorm() / (2 * l_ * l_));
        p.covariance = v.asDiagonal() * K * v.asDiagonal();
        if (with_gradient) {
            p.dmean.resize(q, d_);
            p.dcovariance.assign(q * d_, Eigen::MatrixXd::Zero(q, q));
            for (Eigen::Index i = 0; i < q; ++i)
                for (int j = 0; j < d_; ++j) {
                    p.dmean(i, j) = a_(j) * std::cos(X(i, j));
                    const double dv = -s1_ * std::sin(X(i, j));
                    Eigen::MatrixXd& D = p.dcovariance[i * d_ + j];
                    for (Eigen::Index k = 0; k < q; ++k) {
                        // d/dx_ij of v_i v_k K_ik (k != i), and of v_i^2 (k == i, K_ii = 1).
                        double val;
                        if (k == i) {
                            val = 2.0 * v(i) * dv;
                        } else {
                            const double dK = -K(i, k) * (X(i, j) - X(k, j)) / (l_ * l_);
                            val = dv * v(k) * K(i, k) + v(i) * v(k) * dK;
                        }
                        D(i, k) = val;
                        D(k, i) = val;
                    }
                }
        }
        return p;
    }

private:
    int d_;
    double c_, s0_, s1_, l_;
    Eigen::VectorXd a_;
};

// p(valid | x) = logistic(2 - 3 |x - centre|^2): smooth, between 0 and 1.
class ToyValidity : public ValidityModel {
public:
    explicit ToyValidity(int d) : d_(d) {}
    int dim() const override { return d_; }
    Eigen::VectorXd probability_valid(const Eigen::MatrixXd& X,
                                      Eigen::MatrixXd* gradient = nullptr) const override {
        Eigen::VectorXd p(X.rows());
        if (gradient) gradient->resize(X.rows(), d_);
        for (Eigen::Index i = 0; i < X.rows(); ++i) {
            const Eigen::RowVectorXd r = X.row(i).array() - 0.5;
            const double t = 2.0 - 3.0 * r.squaredNorm();
            p(i) = 1.0 / (1.0 + std::exp(-t));
            if (gradient) gradient->row(i) = p(i) * (1 - p(i)) * (-6.0) * r;
        }
        return p;
    }

private:
    int d_;
};

inline Eigen::MatrixXd normal_samples(int rows, int cols, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n;
    Eigen::MatrixXd Z(rows, cols);
    for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) Z(i, j) = n(rng);
    return Z;
}

// Central finite differences of f at X (q x d).
template <class F>
Eigen::MatrixXd finite_difference(F f, const Eigen::MatrixXd& X, double h = 1e-6) {
    Eigen::MatrixXd g(X.rows(), X.cols());
    for (Eigen::Index i = 0; i < X.rows(); ++i)
        for (Eigen::Index j = 0; j < X.cols(); ++j) {
            Eigen::MatrixXd a = X, b = X;
            a(i, j) += h;
            b(i, j) -= h;
            g(i, j) = (f(a) - f(b)) / (2 * h);
        }
    return g;
}

}  // namespace alignd::test
