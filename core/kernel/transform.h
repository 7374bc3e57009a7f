// The input transform T of the latent beamline kernel, k(x, x') = a^2 f(|T (x - x')|) with
// T = D exp(S) (Eq. 12 of Morris et al. 2024): D diagonal positive (D_ii = 1 / lengthscale_i), S
// skew-symmetric, so exp(S) is a rotation and D scales the rotated axes.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <string_view>
#include <vector>

namespace alignd::kernel {

enum class TransformKind {
    latent,     // T = D exp(S), S block-diagonal over the latent groups
    ard,        // T = D (S = 0): one lengthscale per dimension
    isotropic,  // T = I / lengthscale
};

TransformKind transform_from_string(std::string_view name);  // "latent", "ard", "isotropic"
std::string to_string(TransformKind kind);

// Dimensions declared coupled share rotations. Each group lists dimension indices (0-based);
// dimensions in no group are not rotated. An empty list under `latent` means one group of all d.
using LatentGroups = std::vector<std::vector<int>>;

// Parameters, in this order: log lengthscales (d, or 1 for isotropic), then the free entries of S,
// group by group, S_ij for i < j in row-major order within the group (S_ji = -S_ij).
class Transform {
public:
    Transform(TransformKind kind, int dim, LatentGroups groups = {});

    TransformKind kind() const { return kind_; }
    int dim() const { return dim_; }
    int num_lengthscales() const { return kind_ == TransformKind::isotropic ? 1 : dim_; }
    int num_skew() const { return num_skew_; }
    int num_parameters() const { return num_lengthscales() + num_skew_; }
    // The groups actually used (empty for ard and isotropic).
    const LatentGroups& groups() const { return groups_; }

    // S (d x d, skew-symmetric) from the skew entries.
    Eigen::MatrixXd skew_matrix(const Eigen::VectorXd& params) const;
    // T = D exp(S).
    Eigen::MatrixXd matrix(const Eigen::VectorXd& params) const;
    // Chain rule: given G = d objective / d T, writes d objective / d params into `grad`
    // (added to its contents). The S part uses the adjoint of the Frechet derivative of exp,
    // <G, L(S, E)> = <L(S^T, G), E>, evaluated by the block-triangular exponential
    // exp([[S^T, G'], [0, S^T]]) (Higham, Functions of Matrices, Eq. 10.15).
    void backprop(const Eigen::VectorXd& params, const Eigen::MatrixXd& G,
                  Eigen::Ref<Eigen::VectorXd> grad) const;

    // Human-readable parameter names ("lengthscale[2]", "skew[0,3]").
    std::vector<std::string> parameter_names() const;

private:
    TransformKind kind_;
    int dim_;
    LatentGroups groups_;
    int num_skew_ = 0;
};

}  // namespace alignd::kernel
