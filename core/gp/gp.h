// Exact Gaussian-process regression with the latent beamline kernel (Morris et al. 2024, sections
// 3 and 5.1). Inputs are normalized to [0,1]^d (see normalize.h); outputs are standardized
// internally (mean and population standard deviation); constant mean; homoskedastic noise learned
// above a floor, plus optional known per-point noise (Dirichlet classifier). All hyperparameters
// live in standardized output units; posteriors are returned in output units.
//
// Hyperparameter vector (the optimizer's coordinates):
//   [ log outputscale a^2, log lengthscales (d, or 1 if isotropic), skew entries of S (see
//     transform.h), log noise variance, constant mean ]
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/gp/fit_options.h"
#include "core/gp/priors.h"
#include "core/kernel/kernel.h"
#include "core/model/model.h"

namespace alignd::gp {

struct GPOptions {
    kernel::KernelOptions kernel;
    Priors priors;
    // Lower bound of the learned noise variance, standardized units (the paper's jitter). Measured
    // noise sits far above it; it matters where a maximum is refined to a few 1e-6 of the output's
    // spread, which a floor of 1e-6 (a noise sd of 1e-3 of that spread) blurred (docs/gp.md).
    // Ill-conditioned factors still fall back on the jitter ladder.
    double noise_floor = 1e-9;
    bool learn_noise = true;  // false: noise stays at its set value (at least the floor)
    bool learn_mean = true;   // false: constant mean stays at its set value (0 = the data mean)
};

class GaussianProcess : public alignd::Model {
public:
    GaussianProcess(int dim, GPOptions options = {});

    // --- data -------------------------------------------------------------------------------
    // X is n x d (normalized), y has n entries (output units), known_noise (if given) n variances in
    // output units squared added to the learned noise. Throws InvalidInput on a NaN/inf in X or y
    // (naming the row), on negative known noise or on a shape mismatch; the model is unchanged then.
    // Recomputes the output standardization and factorizes with the current hyperparameters.
    void set_data(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                  const std::optional<Eigen::VectorXd>& known_noise = std::nullopt);
    // Appends observations without refitting: hyperparameters and standardization stay, the
    // Cholesky factor grows by one row per point (O(n^2) each). Same validation as set_data.
    void add_observations(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                          const std::optional<Eigen::VectorXd>& known_noise = std::nullopt);
    // A copy conditioned on extra (fantasy) observations, for sequential greedy batches.
    GaussianProcess condition_on(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) const;

    // --- fitting ------------------------------------------------------------------------------
    // Maximizes log p(y|theta) + log p(theta) with NLopt LD_LBFGS in log space within bounds:
    // the warm start (previous fit) plus random restarts; keeps the best. Re-standardizes y first.
    FitReport fit(const FitOptions& options = {});
    // Fits one hyperparameter vector shared by several models of the same layout (same dimension
    // and options; typically the same inputs with different targets, as the Dirichlet classifier's
    // class GPs): maximizes sum_m log p(y_m | theta) + log p(theta), the prior counted once. Each
    // model's constant mean is not shared and stays at its set value. Starts as fit() does, from
    // the first model. The report's log_marginal_likelihood is the sum over the models.
    static FitReport fit_shared(const std::vector<GaussianProcess*>& models, const FitOptions& options = {});

    // log p(y | theta) of the standardized targets (Rasmussen and Williams Eq. 2.30) and its
    // gradient in the hyperparameter vector (Eq. 5.9).
    double log_marginal_likelihood() const;
    Eigen::VectorXd log_marginal_likelihood_gradient() const;
    // Leave-one-out log predictive probability sum_i log p(y_i | X, y_-i, theta) of the standardized
    // targets at the current hyperparameters (Rasmussen and Williams Eq. 5.10-5.12), for comparing
    // fitted models of different flexibility on the same data.
    double leave_one_out_log_predictive() const;
    // log p(theta) and the penalized objective, each optionally with the gradient.
    double log_prior(Eigen::VectorXd* gradient = nullptr) const;
    double objective(Eigen::VectorXd* gradient = nullptr) const;

    // --- Model -------------------------------------------------------------------------------
    int dim() const override { return dim_; }
    int num_observations() const override { return static_cast<int>(X_.rows()); }
    Posterior posterior(const Eigen::MatrixXd& X, bool with_gradient = false) const override;
    MarginalPosterior marginal_posterior(const Eigen::MatrixXd& X, bool with_gradient = false) const override;
    double noise_variance() const override;  // output units squared

    // --- hyperparameters ------------------------------------------------------------------------
    int num_hyperparameters() const;
    Eigen::VectorXd hyperparameters() const { return theta_; }
    // Sets the vector (clamped into bounds) and refactorizes.
    void set_hyperparameters(const Eigen::VectorXd& theta);
    std::vector<std::string> hyperparameter_names() const;
    Eigen::VectorXd lower_bounds() const;
    Eigen::VectorXd upper_bounds() const;

    double outputscale() const;                // a^2, standardized units
    Eigen::VectorXd lengthscales() const;      // d entries (isotropic: d equal entries)
    Eigen::VectorXd skew() const;              // the free entries of S
    Eigen::MatrixXd skew_matrix() const;       // S
    double noise() const;                      // noise variance, standardized units
    double mean_constant() const;              // standardized units
    Eigen::MatrixXd transform_matrix() const;  // T = D exp(S)
    void set_outputscale(double a2);
    void set_lengthscales(const Eigen::VectorXd& lengthscales);  // d entries (isotropic: 1)
    void set_skew(const Eigen::VectorXd& skew);
    void set_noise(double noise_variance);
    void set_mean_constant(double mean);

    // --- introspection ------------------------------------------------------------------------
    const GPOptions& options() const { return options_; }
    const kernel::Kernel& kernel() const { return kernel_; }
    const Eigen::MatrixXd& train_inputs() const { return X_; }
    Eigen::VectorXd train_targets() const;            // output units
    double output_offset() const { return y_mean_; }  // y_std = (y - offset) / scale
    double output_scale() const { return y_scale_; }
    // Diagonal jitter the last factorization needed beyond the noise (0 when none), standardized.
    double jitter() const { return jitter_; }

private:
    struct Workspace;
    void validate(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                  const std::optional<Eigen::VectorXd>& known_noise, const char* where) const;
    void standardize();
    void refactorize();
    // Factorizes K(theta) + noise I + diag(known) into ws (with the jitter ladder); throws NumericalError.
    void factorize(const Eigen::VectorXd& theta, kernel::Kernel& k, Workspace& ws) const;
    double lml(const Eigen::VectorXd& theta, const Workspace& ws) const;
    void lml_gradient(const Eigen::VectorXd& theta, const kernel::Kernel& k, Workspace& ws,
                      Eigen::Ref<Eigen::VectorXd> grad) const;
    Eigen::VectorXd default_hyperparameters() const;
    std::vector<Eigen::VectorXd> fit_starts(const FitOptions& options) const;
    Eigen::VectorXd clamped(Eigen::VectorXd theta) const;
    int idx_noise() const { return 1 + kernel_.transform().num_parameters(); }
    int idx_mean() const { return idx_noise() + 1; }

    int dim_;
    GPOptions options_;
    kernel::Kernel kernel_;
    Eigen::VectorXd theta_;
    bool fitted_ = false;

    // Data and the factorization of K + noise I + diag(known) at theta_.
    Eigen::MatrixXd X_, Z_;          // inputs and T-transformed inputs (rows T x_i)
    Eigen::VectorXd y_, known_raw_;  // targets and known noise, output units
    Eigen::VectorXd y_std_, known_;  // the same, standardized
    double y_mean_ = 0.0, y_scale_ = 1.0;
    Eigen::MatrixXd L_;      // lower Cholesky factor (n x n), upper part zero
    Eigen::VectorXd alpha_;  // K^-1 (y_std - m)
    double jitter_ = 0.0;
};

}  // namespace alignd::gp
