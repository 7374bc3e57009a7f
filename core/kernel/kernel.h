// The stationary kernel k(x, x') = a^2 f(|T (x - x')|) on normalized inputs, with its gradients in
// every hyperparameter and in x. Hyperparameters: [log a^2, transform parameters...].
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/kernel/radial.h"
#include "core/kernel/transform.h"

namespace alignd::kernel {

struct KernelOptions {
    Radial radial = Radial::matern52;
    TransformKind transform = TransformKind::latent;
    LatentGroups latent_groups;  // see transform.h; empty = all dimensions coupled
};

class Kernel {
public:
    Kernel(const KernelOptions& options, int dim);

    const KernelOptions& options() const { return options_; }
    const Transform& transform() const { return transform_; }
    int dim() const { return transform_.dim(); }
    int num_hyperparameters() const { return 1 + transform_.num_parameters(); }
    std::vector<std::string> hyperparameter_names() const;

    // Sets [log outputscale, transform params] and precomputes T once.
    void set_hyperparameters(const Eigen::VectorXd& theta);
    const Eigen::VectorXd& hyperparameters() const { return theta_; }
    double outputscale() const { return outputscale_; }  // a^2
    const Eigen::MatrixXd& transform_matrix() const { return T_; }

    // Z = X T^T: rows are T x_i. Kernel values depend on inputs only through Z.
    Eigen::MatrixXd transform_inputs(const Eigen::MatrixXd& X) const { return X * T_.transpose(); }

    // K(i, j) = a^2 f(|z1_i - z2_j|) from transformed inputs; K is resized. R (if given) receives the
    // distances r_ij.
    void gram(const Eigen::MatrixXd& Z1, const Eigen::MatrixXd& Z2, Eigen::MatrixXd& K,
              Eigen::MatrixXd* R = nullptr) const;

    // gram(Z, Z, K, R) for the training inputs: distances and kernel values for the lower triangle
    // only (half the exponentials), mirrored. Same values as gram(Z, Z, ...).
    void gram_symmetric(const Eigen::MatrixXd& Z, Eigen::MatrixXd& K, Eigen::MatrixXd* R = nullptr) const;

    // Chain rule through a symmetric Gram matrix K(X, X): given W = d objective / d K (n x n,
    // symmetric) and R (the distances gram() produced), adds d objective / d theta to `grad`
    // (size num_hyperparameters()). W is overwritten (used as scratch, no n x n allocation).
    // Cost O(n^2 d + n d^2) plus one 2m x 2m exponential per group.
    void backprop_gram(const Eigen::MatrixXd& X, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R,
                       Eigen::MatrixXd& W, Eigen::Ref<Eigen::VectorXd> grad) const;

    // Gradient in x of k(x, x2_j) for every row j: returns n2 x d, row j = d k(x, x2_j) / d x,
    // = a^2 f'(r)/r T^T (T x - z2_j). `z` is T x.
    void gradient_x(const Eigen::RowVectorXd& z, const Eigen::MatrixXd& Z2, Eigen::MatrixXd& out) const;

private:
    KernelOptions options_;
    Transform transform_;
    Eigen::VectorXd theta_;
    double outputscale_ = 1.0;
    Eigen::MatrixXd T_;
};

}  // namespace alignd::kernel
