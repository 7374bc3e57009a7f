#include "core/acquisition/sampler.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace alignd::acquisition {

Eigen::MatrixXd cholesky_with_jitter(const Eigen::MatrixXd& covariance) {
    const Eigen::Index q = covariance.rows();
    Eigen::LLT<Eigen::MatrixXd> llt(covariance);
    if (llt.info() == Eigen::Success) return llt.matrixL();
    const double scale = std::max(covariance.diagonal().mean(), 1e-300);
    double jitter = 1e-10;
    for (; jitter <= 1.0001e-4; jitter *= 10.0) {
        Eigen::MatrixXd c = covariance;
        c.diagonal().array() += jitter * scale;
        llt.compute(c);
        if (llt.info() == Eigen::Success) return llt.matrixL();
    }
    std::ostringstream msg;
    msg << "Cholesky of the " << q << "x" << q << " posterior covariance failed with jitter up to 1e-4 x "
        << scale << " (non-finite or indefinite covariance)";
    throw NumericalError(msg.str());
}

Eigen::MatrixXd cholesky_adjoint(const Eigen::MatrixXd& L, const Eigen::MatrixXd& dL) {
    // Forward: dL = L Phi(L^-1 dSigma L^-T), Phi = lower triangle with halved diagonal. Its adjoint
    // is dSigma_bar = sym(L^-T Phi(L^T Lbar) L^-1).
    Eigen::MatrixXd P = L.transpose() * dL.triangularView<Eigen::Lower>().toDenseMatrix();
    P = P.triangularView<Eigen::Lower>();
    P.diagonal() *= 0.5;
    const auto Lt = L.triangularView<Eigen::Lower>();
    // S = L^-T P L^-1: solve L^T S1 = P, then S L = S1 -> L^T S^T = S1^T.
    const Eigen::MatrixXd S1 = Lt.transpose().solve(P);
    const Eigen::MatrixXd S = Lt.transpose().solve(S1.transpose()).transpose();
    return 0.5 * (S + S.transpose());
}

PathwiseSamples FitnessSampler::sample_batches(const Eigen::MatrixXd& X, int q, int num_samples) const {
    if (q < 1 || X.rows() % q != 0)
        throw InvalidInput("sample_batches: " + std::to_string(X.rows()) + " rows do not form batches of " +
                           std::to_string(q));
    const int S = num_samples > 0 ? std::min(num_samples, this->num_samples()) : this->num_samples();
    PathwiseSamples out;
    out.values.resize(S, X.rows());
    out.mean.resize(X.rows());
    for (Eigen::Index b = 0; b < X.rows(); b += q) {
        const PathwiseSamples one = sample(X.middleRows(b, q), false);
        out.values.middleCols(b, q) = one.values.topRows(S);
        out.mean.segment(b, q) = one.mean;
    }
    return out;
}

GaussianSampler::GaussianSampler(std::shared_ptr<const Model> model, Eigen::MatrixXd base_samples)
    : model_(std::move(model)), base_samples_(std::move(base_samples)) {
    if (!model_) throw InvalidInput("GaussianSampler needs a model");
    if (base_samples_.rows() < 1 || base_samples_.cols() < 1)
        throw InvalidInput("GaussianSampler needs at least one base sample");
}

PathwiseSamples GaussianSampler::sample(const Eigen::MatrixXd& X, bool with_gradient) const {
    const Eigen::Index q = X.rows();
    if (q > base_samples_.cols())
        throw InvalidInput("batch of " + std::to_string(q) + " points exceeds the " +
                           std::to_string(base_samples_.cols()) + " columns of base samples");
    auto post = std::make_shared<Posterior>(model_->posterior(X, with_gradient));
    const Eigen::MatrixXd L = cholesky_with_jitter(post->covariance);
    const Eigen::MatrixXd Z = base_samples_.leftCols(q);  // S x q
    PathwiseSamples out;
    out.mean = post->mean;
    out.values = (Z * L.transpose()).rowwise() + post->mean.transpose();  // y_s = mu + L z_s
    if (with_gradient) {
        const int d = static_cast<int>(X.cols());
        out.pullback = [post, L, Z, d](const Eigen::MatrixXd& G, const Eigen::VectorXd& gmean) {
            const Eigen::Index q = L.rows();
            // dA/dmu_i = sum_s G_si + gmean_i; dA/dL = G^T Z (lower part only).
            const Eigen::VectorXd gmu = G.colwise().sum().transpose() + gmean;
            const Eigen::MatrixXd dSigma = cholesky_adjoint(L, G.transpose() * Z);
            Eigen::MatrixXd grad(q, d);
            for (Eigen::Index i = 0; i < q; ++i)
                for (int j = 0; j < d; ++j)
                    grad(i, j) = gmu(i) * post->dmean(i, j) +
                                 (dSigma.cwiseProduct(post->dcovariance[i * d + j])).sum();
            return grad;
        };
    }
    return out;
}

PathwiseSamples GaussianSampler::sample_batches(const Eigen::MatrixXd& X, int q, int num_samples) const {
    if (q < 1 || X.rows() % q != 0)
        throw InvalidInput("sample_batches: " + std::to_string(X.rows()) + " rows do not form batches of " +
                           std::to_string(q));
    if (q > base_samples_.cols())
        throw InvalidInput("batch of " + std::to_string(q) + " points exceeds the " +
                           std::to_string(base_samples_.cols()) + " columns of base samples");
    const Posterior post = model_->posterior(X, false);
    const Eigen::Index S =
        num_samples > 0 ? std::min<Eigen::Index>(num_samples, base_samples_.rows()) : base_samples_.rows();
    const Eigen::MatrixXd Z = base_samples_.topLeftCorner(S, q);
    PathwiseSamples out;
    out.mean = post.mean;
    out.values.resize(S, X.rows());
    for (Eigen::Index b = 0; b < X.rows(); b += q) {
        const Eigen::MatrixXd L = cholesky_with_jitter(post.covariance.block(b, b, q, q));
        out.values.middleCols(b, q) = (Z * L.transpose()).rowwise() + post.mean.segment(b, q).transpose();
    }
    return out;
}

}  // namespace alignd::acquisition
