#include "core/kernel/kernel.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace alignd::kernel {

namespace {

// In place: distances r -> a^2 f(r), one vectorized exponential per entry. In-place and
// coefficient-wise, so no n x n temporary is allocated (at n = 128 a temporary is 128 KiB, which
// glibc serves by mmap, and the page faults cost more than the arithmetic).
template <typename A>
void radial_in_place(Radial radial, double a2, A&& r) {
    const double s3 = std::sqrt(3.0), s5 = std::sqrt(5.0);
    switch (radial) {
        case Radial::matern12:
            r = a2 * (-r).exp();
            return;
        case Radial::matern32:
            r = a2 * (1.0 + s3 * r) * (-s3 * r).exp();
            return;
        case Radial::matern52:
            r = a2 * (1.0 + s5 * r + (5.0 / 3.0) * r.square()) * (-s5 * r).exp();
            return;
        case Radial::rbf:
            r = a2 * (-0.5 * r.square()).exp();
            return;
    }
}

// In place: W -> W * a^2 f'(r)/r, computed from K = a^2 f(r) without a second exponential (for
// f = poly(r) e^{-c r}, f'(r)/r is f times a ratio of polynomials).
template <typename A, typename B>
void times_dvalue_over_r(Radial radial, const A& K, const A& r, B&& W) {
    const double s3 = std::sqrt(3.0), s5 = std::sqrt(5.0);
    switch (radial) {
        case Radial::matern12:
            W = (r > 0.0).select(-W * K / r, 0.0);
            return;
        case Radial::matern32:
            W = -3.0 * W * K / (1.0 + s3 * r);
            return;
        case Radial::matern52:
            W = (-5.0 / 3.0) * W * (1.0 + s5 * r) * K / (1.0 + s5 * r + (5.0 / 3.0) * r.square());
            return;
        case Radial::rbf:
            W = -W * K;
            return;
    }
}

}  // namespace

Kernel::Kernel(const KernelOptions& options, int dim)
    : options_(options), transform_(options.transform, dim, options.latent_groups) {
    theta_ = Eigen::VectorXd::Zero(num_hyperparameters());
    set_hyperparameters(theta_);
}

std::vector<std::string> Kernel::hyperparameter_names() const {
    std::vector<std::string> names{"outputscale"};
    for (auto& n : transform_.parameter_names()) names.push_back(n);
    return names;
}

void Kernel::set_hyperparameters(const Eigen::VectorXd& theta) {
    if (theta.size() != num_hyperparameters())
        throw InvalidInput("kernel: expected " + std::to_string(num_hyperparameters()) +
                           " hyperparameters, got " + std::to_string(theta.size()));
    theta_ = theta;
    outputscale_ = std::exp(theta(0));
    T_ = transform_.matrix(theta.tail(transform_.num_parameters()));
}

void Kernel::gram(const Eigen::MatrixXd& Z1, const Eigen::MatrixXd& Z2, Eigen::MatrixXd& K,
                  Eigen::MatrixXd* R) const {
    // Distances from explicit differences (not |a|^2 + |b|^2 - 2ab, which loses the small ones).
    const Eigen::Index n1 = Z1.rows(), n2 = Z2.rows(), d = Z1.cols();
    K.resize(n1, n2);
    for (Eigen::Index j = 0; j < n2; ++j) {
        auto col = K.col(j);
        col.setZero();
        for (Eigen::Index k = 0; k < d; ++k) col.array() += (Z1.col(k).array() - Z2(j, k)).square();
    }
    K.array() = K.array().sqrt();
    if (R) *R = K;
    radial_in_place(options_.radial, outputscale_, K.array());
}

void Kernel::gram_symmetric(const Eigen::MatrixXd& Z, Eigen::MatrixXd& K, Eigen::MatrixXd* R) const {
    const Eigen::Index n = Z.rows(), d = Z.cols();
    K.resize(n, n);
    for (Eigen::Index j = 0; j < n; ++j) {
        auto col = K.col(j).tail(n - j);  // rows j..n-1
        col.setZero();
        for (Eigen::Index k = 0; k < d; ++k) col.array() += (Z.col(k).tail(n - j).array() - Z(j, k)).square();
        col.array() = col.array().sqrt();
    }
    K.triangularView<Eigen::StrictlyUpper>() = K.transpose();
    if (R) *R = K;
    for (Eigen::Index j = 0; j < n; ++j)
        radial_in_place(options_.radial, outputscale_, K.col(j).tail(n - j).array());
    K.triangularView<Eigen::StrictlyUpper>() = K.transpose();
}

void Kernel::backprop_gram(const Eigen::MatrixXd& X, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R,
                           Eigen::MatrixXd& W, Eigen::Ref<Eigen::VectorXd> grad) const {
    // d/dlog a^2: K is proportional to a^2.
    grad(0) += (W.array() * K.array()).sum();
    // d K_ij / d T = a^2 f'(r)/r (T delta_ij) delta_ij^T with delta_ij = x_i - x_j, so with
    // C_ij = W_ij a^2 f'(r_ij)/r_ij, d/dT = T sum_ij C_ij delta delta^T = 2 T (X^T diag(C 1) X - X^T C X).
    times_dvalue_over_r(options_.radial, K.array(), R.array(), W.array());
    const Eigen::MatrixXd& C = W;
    const Eigen::VectorXd c1 = C.rowwise().sum();
    const Eigen::MatrixXd CX = C * X;
    const Eigen::MatrixXd P = 2.0 * (X.transpose() * c1.asDiagonal() * X - X.transpose() * CX);
    transform_.backprop(theta_.tail(transform_.num_parameters()), T_ * P,
                        grad.tail(transform_.num_parameters()));
}

void Kernel::gradient_x(const Eigen::RowVectorXd& z, const Eigen::MatrixXd& Z2, Eigen::MatrixXd& out) const {
    const Eigen::Index n2 = Z2.rows();
    out = (-Z2).rowwise() + z;  // rows z - z2_j
    const Radial radial = options_.radial;
    for (Eigen::Index j = 0; j < n2; ++j) {
        const double r = out.row(j).norm();
        out.row(j) *= outputscale_ * radial_dvalue_over_r(radial, r);
    }
    out = out * T_;
}

}  // namespace alignd::kernel
