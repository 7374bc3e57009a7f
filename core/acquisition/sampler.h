// Pathwise posterior samples of the fitness for Monte-Carlo acquisition (the reparameterization
// trick, Wilson et al. 2018): y_s = mu + L z_s with L the Cholesky factor of the posterior
// covariance and z_s fixed quasi-random normal base samples (common random numbers), so the
// acquisition is a deterministic, differentiable function of X.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <memory>

#include "core/model/model.h"

namespace alignd::acquisition {

struct PathwiseSamples {
    Eigen::MatrixXd values;  // S x q: sample s of the fitness at point i
    Eigen::VectorXd mean;    // q: posterior mean of the fitness at point i
    // Vector-Jacobian product: given dA/dvalues (S x q) and dA/dmean (q), returns dA/dX (q x d).
    // Empty unless sample() was asked for gradients.
    std::function<Eigen::MatrixXd(const Eigen::MatrixXd&, const Eigen::VectorXd&)> pullback;
};

class FitnessSampler {
public:
    virtual ~FitnessSampler() = default;
    virtual int dim() const = 0;
    virtual int num_samples() const = 0;
    virtual int max_batch() const = 0;  // q at most the width of the base samples
    virtual PathwiseSamples sample(const Eigen::MatrixXd& X, bool with_gradient) const = 0;
    // Samples of many independent batches at once, without gradients: X stacks n batches of q rows
    // (n q x d) and each batch is sampled jointly, exactly as sample() would, with the same base
    // samples (only the first `num_samples` of them when positive and fewer than all). Used to
    // score raw candidates; the default calls sample() per batch.
    virtual PathwiseSamples sample_batches(const Eigen::MatrixXd& X, int q, int num_samples = 0) const;
};

// Samples of one Gaussian model (a GP, or the affine fitness of independent GPs).
class GaussianSampler : public FitnessSampler {
public:
    // base_samples: S x q_max standard-normal draws, fixed for the sampler's lifetime.
    GaussianSampler(std::shared_ptr<const Model> model, Eigen::MatrixXd base_samples);
    int dim() const override { return model_->dim(); }
    int num_samples() const override { return static_cast<int>(base_samples_.rows()); }
    int max_batch() const override { return static_cast<int>(base_samples_.cols()); }
    PathwiseSamples sample(const Eigen::MatrixXd& X, bool with_gradient) const override;
    // One joint posterior over every row (its q x q diagonal blocks are the batches' posteriors),
    // so the model's per-call work (transforming inputs, cross-covariances) is shared.
    PathwiseSamples sample_batches(const Eigen::MatrixXd& X, int q, int num_samples = 0) const override;

private:
    std::shared_ptr<const Model> model_;
    Eigen::MatrixXd base_samples_;
};

// Lower Cholesky factor of a covariance, adding diagonal jitter 1e-10, 1e-9, ... 1e-4 times the
// mean variance when the plain factorization fails (near-duplicate points make Sigma singular).
// Throws NumericalError naming q and the largest jitter tried.
Eigen::MatrixXd cholesky_with_jitter(const Eigen::MatrixXd& covariance);

// Reverse-mode derivative of the Cholesky factorization (Murray 2016): given dA/dL for the
// lower-triangular L = chol(Sigma), returns the symmetric dA/dSigma.
Eigen::MatrixXd cholesky_adjoint(const Eigen::MatrixXd& L, const Eigen::MatrixXd& dL);

}  // namespace alignd::acquisition
