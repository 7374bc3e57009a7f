#include "core/kernel/transform.h"

#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/error.h"

namespace alignd::kernel {

TransformKind transform_from_string(std::string_view name) {
    if (name == "latent") return TransformKind::latent;
    if (name == "ard") return TransformKind::ard;
    if (name == "isotropic") return TransformKind::isotropic;
    throw InvalidInput("unknown kernel transform '" + std::string(name) +
                       "' (expected latent, ard or isotropic)");
}

std::string to_string(TransformKind kind) {
    switch (kind) {
        case TransformKind::latent:
            return "latent";
        case TransformKind::ard:
            return "ard";
        case TransformKind::isotropic:
            return "isotropic";
    }
    return "?";
}

Transform::Transform(TransformKind kind, int dim, LatentGroups groups) : kind_(kind), dim_(dim) {
    if (dim < 1)
        throw InvalidInput("kernel transform: dimension must be at least 1, got " + std::to_string(dim));
    if (kind != TransformKind::latent) return;
    if (groups.empty()) {
        groups.emplace_back();
        for (int i = 0; i < dim; ++i) groups.back().push_back(i);
    }
    std::vector<int> owner(static_cast<std::size_t>(dim), -1);
    for (std::size_t g = 0; g < groups.size(); ++g) {
        for (int i : groups[g]) {
            if (i < 0 || i >= dim)
                throw InvalidInput("latent group " + std::to_string(g) + ": dimension index " +
                                   std::to_string(i) + " outside [0, " + std::to_string(dim) + ")");
            if (owner[static_cast<std::size_t>(i)] >= 0)
                throw InvalidInput("latent groups: dimension " + std::to_string(i) + " appears in groups " +
                                   std::to_string(owner[static_cast<std::size_t>(i)]) + " and " +
                                   std::to_string(g));
            owner[static_cast<std::size_t>(i)] = static_cast<int>(g);
        }
        const int m = static_cast<int>(groups[g].size());
        if (m >= 2) {
            num_skew_ += m * (m - 1) / 2;
            groups_.push_back(groups[g]);
        }
    }
}

Eigen::MatrixXd Transform::skew_matrix(const Eigen::VectorXd& params) const {
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(dim_, dim_);
    int p = num_lengthscales();
    for (const auto& g : groups_)
        for (std::size_t a = 0; a < g.size(); ++a)
            for (std::size_t b = a + 1; b < g.size(); ++b) {
                S(g[a], g[b]) = params(p);
                S(g[b], g[a]) = -params(p);
                ++p;
            }
    return S;
}

Eigen::MatrixXd Transform::matrix(const Eigen::VectorXd& params) const {
    Eigen::VectorXd inv_lengthscale(dim_);
    if (kind_ == TransformKind::isotropic)
        inv_lengthscale.setConstant(std::exp(-params(0)));
    else
        inv_lengthscale = (-params.head(dim_)).array().exp();
    Eigen::MatrixXd T = Eigen::MatrixXd::Identity(dim_, dim_);
    // exp of a block-diagonal S is block-diagonal: one small exponential per latent group.
    const Eigen::MatrixXd S = groups_.empty() ? Eigen::MatrixXd() : skew_matrix(params);
    for (const auto& g : groups_) {
        const auto m = static_cast<Eigen::Index>(g.size());
        Eigen::MatrixXd block(m, m);
        for (Eigen::Index a = 0; a < m; ++a)
            for (Eigen::Index b = 0; b < m; ++b) block(a, b) = S(g[a], g[b]);
        const Eigen::MatrixXd Q = block.exp();
        for (Eigen::Index a = 0; a < m; ++a)
            for (Eigen::Index b = 0; b < m; ++b) T(g[a], g[b]) = Q(a, b);
    }
    return inv_lengthscale.asDiagonal() * T;
}

void Transform::backprop(const Eigen::VectorXd& params, const Eigen::MatrixXd& G,
                         Eigen::Ref<Eigen::VectorXd> grad) const {
    // T = D Q: d/dD_kk = (G Q^T)_kk, and D_kk = exp(-log lengthscale_k).
    Eigen::VectorXd inv_lengthscale(dim_);
    if (kind_ == TransformKind::isotropic)
        inv_lengthscale.setConstant(std::exp(-params(0)));
    else
        inv_lengthscale = (-params.head(dim_)).array().exp();
    const Eigen::MatrixXd T = matrix(params);
    // G Q^T = G T^T D^-1, so (G Q^T)_kk = (G T^T)_kk / D_kk and d/dlog l_k = -(G T^T)_kk.
    const Eigen::VectorXd gtt = (G * T.transpose()).diagonal();
    if (kind_ == TransformKind::isotropic)
        grad(0) += -gtt.sum();
    else
        grad.head(dim_) += -gtt;
    if (groups_.empty()) return;
    // d/dQ = D G. For each group block, d/dS = L(S^T, (D G)_block), the upper-right block of
    // exp([[S^T, H], [0, S^T]]) (Higham 2008, Eq. 10.15; the Frechet derivative's adjoint is
    // L(S^T, .)), and d/dS_ij for the free entry (S_ji = -S_ij) is M_ij - M_ji.
    const Eigen::MatrixXd H = inv_lengthscale.asDiagonal() * G;
    const Eigen::MatrixXd S = skew_matrix(params);
    int p = num_lengthscales();
    for (const auto& g : groups_) {
        const auto m = static_cast<Eigen::Index>(g.size());
        Eigen::MatrixXd big = Eigen::MatrixXd::Zero(2 * m, 2 * m);
        for (Eigen::Index a = 0; a < m; ++a)
            for (Eigen::Index b = 0; b < m; ++b) {
                big(a, b) = big(m + a, m + b) = S(g[b], g[a]);  // S^T
                big(a, m + b) = H(g[a], g[b]);
            }
        const Eigen::MatrixXd E = big.exp();
        for (Eigen::Index a = 0; a < m; ++a)
            for (Eigen::Index b = a + 1; b < m; ++b) grad(p++) += E(a, m + b) - E(b, m + a);
    }
}

std::vector<std::string> Transform::parameter_names() const {
    std::vector<std::string> names;
    if (kind_ == TransformKind::isotropic)
        names.push_back("lengthscale");
    else
        for (int i = 0; i < dim_; ++i) names.push_back("lengthscale[" + std::to_string(i) + "]");
    for (const auto& g : groups_)
        for (std::size_t a = 0; a < g.size(); ++a)
            for (std::size_t b = a + 1; b < g.size(); ++b)
                names.push_back("skew[" + std::to_string(g[a]) + "," + std::to_string(g[b]) + "]");
    return names;
}

}  // namespace alignd::kernel
