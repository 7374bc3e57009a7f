// Dirichlet-based GP classification (Milios et al. 2018; Morris et al. 2024 section 5.2). Each class
// c gets a GP regression on the log-concentration targets y~_i = log a_i - s_i^2 / 2 with known
// heteroskedastic noise s_i^2 = log(1 / a_i + 1), where a_i = 1 + alpha_epsilon if label_i = c and
// alpha_epsilon otherwise (the log-normal moment match of Gamma(a_i, 1)). Class probabilities are
// E[gamma_c / sum_k gamma_k] with log gamma_k ~ N(mu_k(x), sigma_k^2(x)) from the GP posteriors,
// computed by Monte Carlo with fixed quasi-random normal base samples (deterministic and smooth in x).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "core/gp/gp.h"
#include "core/model/model.h"

namespace alignd::classifier {

struct DirichletClassifierOptions {
    int num_classes = 2;          // labels are 0 .. num_classes - 1
    int valid_class = 1;          // the class probability_valid() reports (binary: 1 = valid)
    double alpha_epsilon = 0.01;  // Milios et al.'s alpha_epsilon
    int num_samples = 256;        // Monte-Carlo base samples (Sobol through the inverse normal CDF)
    std::uint64_t seed = 0;
    // Constant mean of every class GP fixed halfway between the in-class and out-of-class targets
    // (instead of learned around the data mean, which favours the majority class between points).
    bool balanced_mean = true;
    gp::GPOptions gp;  // for every class GP (noise is known per point; a floor is still learned)
    // One kernel hyperparameter vector for all class GPs, fitted jointly (gp::GaussianProcess::
    // fit_shared). Separately fitted class GPs disagree in lengthscale (the minority class's GP,
    // precise only at its few points, takes a shorter one), which shrinks the minority class's region.
    bool shared_hyperparameters = true;
    // Lengthscale prior of the class GPs: log l ~ N(log(d) / 2 - 1.35, 1), a median of 0.37 in 2-D
    // and 0.73 in 8-D (d-scaled as Hvarfner et al. 2024, but about 6x shorter than their prior, the
    // regression default when this was measured, which let small valid regions be smoothed away).
    // Replaces gp.priors.lengthscale; false keeps gp's.
    bool validity_lengthscale_prior = true;
    // Class GPs are fitted with more restarts than the regression default: their objective, under
    // the strongly heteroskedastic Dirichlet noise, has more local optima.
    gp::FitOptions fit{.random_restarts = 4};
};

class DirichletClassifier : public alignd::ValidityModel {
public:
    DirichletClassifier(int dim, DirichletClassifierOptions options = {});

    // Labels must lie in [0, num_classes); throws InvalidInput (naming the row) otherwise or on a
    // NaN in X. Fits every class GP (warm-started from the previous training).
    void train(const Eigen::MatrixXd& X, const std::vector<int>& labels);

    int dim() const override { return dim_; }
    int num_classes() const { return options_.num_classes; }
    int num_observations() const;
    // q x C class probabilities, rows sum to 1. Before any training every class has 1 / C.
    Eigen::MatrixXd probabilities(const Eigen::MatrixXd& X) const;
    Eigen::VectorXd probability_valid(const Eigen::MatrixXd& X,
                                      Eigen::MatrixXd* gradient = nullptr) const override;
    // Most probable class per row.
    std::vector<int> predict(const Eigen::MatrixXd& X) const;

    const gp::GaussianProcess& class_model(int c) const { return models_.at(static_cast<std::size_t>(c)); }

private:
    // Probabilities of class `c` (or all when c < 0) and optionally d p_c / d x.
    Eigen::MatrixXd evaluate(const Eigen::MatrixXd& X, int c, Eigen::MatrixXd* gradient) const;

    int dim_;
    DirichletClassifierOptions options_;
    std::vector<gp::GaussianProcess> models_;
    Eigen::MatrixXd base_samples_;  // num_samples x num_classes
    bool trained_ = false;
};

}  // namespace alignd::classifier
