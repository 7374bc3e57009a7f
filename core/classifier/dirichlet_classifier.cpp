#include "core/classifier/dirichlet_classifier.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/sampling/normal_base_samples.h"

namespace alignd::classifier {

DirichletClassifier::DirichletClassifier(int dim, DirichletClassifierOptions options)
    : dim_(dim), options_(std::move(options)) {
    if (options_.num_classes < 2)
        throw InvalidInput("Dirichlet classifier: need at least 2 classes, got " +
                           std::to_string(options_.num_classes));
    if (options_.valid_class < 0 || options_.valid_class >= options_.num_classes)
        throw InvalidInput("Dirichlet classifier: valid class " + std::to_string(options_.valid_class) +
                           " outside [0, " + std::to_string(options_.num_classes) + ")");
    if (!(options_.alpha_epsilon > 0.0))
        throw InvalidInput("Dirichlet classifier: alpha_epsilon must be positive");
    gp::GPOptions gp_options = options_.gp;
    if (options_.balanced_mean) gp_options.learn_mean = false;
    if (options_.validity_lengthscale_prior)
        gp_options.priors.lengthscale =
            gp::LogNormalPrior{0.5 * std::log(static_cast<double>(dim)) - 1.35, 1.0};
    for (int c = 0; c < options_.num_classes; ++c) models_.emplace_back(dim, gp_options);
    base_samples_ = sampling::normal_base_samples(options_.num_samples, options_.num_classes, options_.seed);
}

int DirichletClassifier::num_observations() const {
    return models_.front().num_observations();
}

void DirichletClassifier::train(const Eigen::MatrixXd& X, const std::vector<int>& labels) {
    if (static_cast<Eigen::Index>(labels.size()) != X.rows() || X.cols() != dim_)
        throw InvalidInput("Dirichlet classifier: X is " + std::to_string(X.rows()) + "x" +
                           std::to_string(X.cols()) + " with " + std::to_string(labels.size()) +
                           " labels; expected n x " + std::to_string(dim_));
    for (std::size_t i = 0; i < labels.size(); ++i)
        if (labels[i] < 0 || labels[i] >= options_.num_classes)
            throw InvalidInput("Dirichlet classifier: label " + std::to_string(labels[i]) +
                               " of observation " + std::to_string(i) + " outside [0, " +
                               std::to_string(options_.num_classes) + ")");
    if (X.rows() == 0) throw InvalidInput("Dirichlet classifier: no observations");
    const Eigen::Index n = X.rows();
    // Milios et al. 2018, section 4: Gamma(a, 1) ~ log-normal with s^2 = log(1/a + 1), mean log a - s^2/2.
    std::vector<gp::GaussianProcess> fitted = models_;
    for (int c = 0; c < options_.num_classes; ++c) {
        Eigen::VectorXd y(n), s2(n);
        for (Eigen::Index i = 0; i < n; ++i) {
            const double a = options_.alpha_epsilon + (labels[static_cast<std::size_t>(i)] == c ? 1.0 : 0.0);
            s2(i) = std::log(1.0 / a + 1.0);
            y(i) = std::log(a) - 0.5 * s2(i);
        }
        auto& model = fitted[static_cast<std::size_t>(c)];
        model.set_data(X, y, s2);
        if (options_.balanced_mean) {
            // Prior mean halfway between the in-class and out-of-class targets (in the GP's
            // standardized units), so that away from the data no class is favoured; the data mean
            // would pull every class towards the majority label and shrink minority regions.
            const double in = std::log(1.0 + options_.alpha_epsilon) -
                              0.5 * std::log(1.0 / (1.0 + options_.alpha_epsilon) + 1.0);
            const double out =
                std::log(options_.alpha_epsilon) - 0.5 * std::log(1.0 / options_.alpha_epsilon + 1.0);
            model.set_mean_constant((0.5 * (in + out) - model.output_offset()) / model.output_scale());
        }
        if (!options_.shared_hyperparameters) {
            gp::FitOptions fit = options_.fit;
            fit.seed = options_.fit.seed + static_cast<std::uint64_t>(c);
            model.fit(fit);
        }
    }
    if (options_.shared_hyperparameters) {
        std::vector<gp::GaussianProcess*> all;
        for (auto& m : fitted) all.push_back(&m);
        gp::GaussianProcess::fit_shared(all, options_.fit);
    }
    models_ = std::move(fitted);  // all or nothing
    trained_ = true;
}

Eigen::MatrixXd DirichletClassifier::evaluate(const Eigen::MatrixXd& X, int c,
                                              Eigen::MatrixXd* gradient) const {
    const Eigen::Index q = X.rows();
    const int C = options_.num_classes;
    if (X.cols() != dim_)
        throw InvalidInput("Dirichlet classifier: points have " + std::to_string(X.cols()) +
                           " columns, expected " + std::to_string(dim_));
    Eigen::MatrixXd P(q, C);
    if (gradient) gradient->setZero(q, dim_);
    if (!trained_) {
        P.setConstant(1.0 / C);
        return P;
    }
    const bool with_gradient = gradient != nullptr;
    std::vector<MarginalPosterior> post;
    for (const auto& m : models_) post.push_back(m.marginal_posterior(X, with_gradient));
    const Eigen::Index S = base_samples_.rows();
    Eigen::VectorXd mu(C), sd(C), f(C), p(C);
    Eigen::MatrixXd dmu(C, dim_), dsd(C, dim_);
    for (Eigen::Index i = 0; i < q; ++i) {
        for (int k = 0; k < C; ++k) {
            const auto& pk = post[static_cast<std::size_t>(k)];
            mu(k) = pk.mean(i);
            sd(k) = std::sqrt(std::max(pk.variance(i), 0.0));
            if (with_gradient) {
                dmu.row(k) = pk.dmean.row(i);
                // d sigma = d sigma^2 / (2 sigma); zero where the variance vanished.
                dsd.row(k) = sd(k) > 1e-150 ? (pk.dvariance.row(i) / (2.0 * sd(k))).eval()
                                            : Eigen::RowVectorXd::Zero(dim_).eval();
            }
        }
        P.row(i).setZero();
        for (Eigen::Index s = 0; s < S; ++s) {
            // pi_c = gamma_c / sum gamma with log gamma = f ~ N(mu, sd^2): a softmax of f.
            f = mu.array() + sd.array() * base_samples_.row(s).transpose().array();
            p = (f.array() - f.maxCoeff()).exp();
            p /= p.sum();
            P.row(i) += p.transpose();
            if (with_gradient) {
                // d softmax_c / d f_k = p_c (delta_ck - p_k); d f_k / d x = dmu_k + z_k dsd_k.
                for (int k = 0; k < C; ++k) {
                    const double w = p(c) * ((k == c ? 1.0 : 0.0) - p(k));
                    gradient->row(i) += w * (dmu.row(k) + base_samples_(s, k) * dsd.row(k));
                }
            }
        }
        P.row(i) /= static_cast<double>(S);
        if (with_gradient) gradient->row(i) /= static_cast<double>(S);
    }
    return P;
}

Eigen::MatrixXd DirichletClassifier::probabilities(const Eigen::MatrixXd& X) const {
    return evaluate(X, -1, nullptr);
}

Eigen::VectorXd DirichletClassifier::probability_valid(const Eigen::MatrixXd& X,
                                                       Eigen::MatrixXd* gradient) const {
    return evaluate(X, options_.valid_class, gradient).col(options_.valid_class);
}

std::vector<int> DirichletClassifier::predict(const Eigen::MatrixXd& X) const {
    const Eigen::MatrixXd P = probabilities(X);
    std::vector<int> out(static_cast<std::size_t>(P.rows()));
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
        Eigen::Index best;
        P.row(i).maxCoeff(&best);
        out[static_cast<std::size_t>(i)] = static_cast<int>(best);
    }
    return out;
}

}  // namespace alignd::classifier
