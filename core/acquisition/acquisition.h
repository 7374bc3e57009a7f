// The one interface every acquisition function implements (paper section 3): a value, and its
// gradient, at a batch of q points in the normalized search domain [0,1]^d. Analytic functions take
// q = 1; Monte-Carlo functions score q points jointly.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "core/model/model.h"

namespace alignd::acquisition {

class Acquisition {
public:
    virtual ~Acquisition() = default;
    virtual int dim() const = 0;
    // Largest q accepted by value(); 1 for analytic functions.
    virtual int max_batch() const = 0;
    // True when value() returns the logarithm of the acquisition (log-EI, qLogEI).
    virtual bool log_space() const = 0;
    // Value of the batch X (q x d) scored jointly; when gradient is not null it is resized to
    // q x d and filled with d value / d X.
    virtual double value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient = nullptr) const = 0;
    // Values of n candidate batches stacked row-wise (n q x d, rows i q .. i q + q - 1 form batch i).
    // The default calls value() per batch; analytic functions evaluate blocks of points at once.
    virtual Eigen::VectorXd values(const Eigen::MatrixXd& candidates, int q) const;
    // Cheaper values for ranking raw candidates before gradient ascent (same layout as values()).
    // Only the order matters there; Monte-Carlo functions use a prefix of their base samples.
    // The default is values().
    virtual Eigen::VectorXd screen_values(const Eigen::MatrixXd& candidates, int q) const {
        return values(candidates, q);
    }
};

// Multiplicative weights of the acquisition: the probability that a point gives a valid reading
// (the Dirichlet classifier) and the probability that each outcome constraint holds. Weighting is
// multiplicative on the acquisition, additive on its logarithm.
class PointWeights {
public:
    PointWeights() = default;
    explicit PointWeights(std::vector<std::shared_ptr<const ValidityModel>> models);
    bool empty() const { return models_.empty(); }
    // sum over models of log p(x_i) for each row of X; dlog (q x d) when not null.
    Eigen::VectorXd log_weights(const Eigen::MatrixXd& X, Eigen::MatrixXd* dlog = nullptr) const;

private:
    std::vector<std::shared_ptr<const ValidityModel>> models_;
};

// What every acquisition of the fitness needs besides the model.
struct AcquisitionContext {
    double best_f = 0.0;  // incumbent f*: best posterior mean of the fitness at observed points
    double scale = 1.0;   // typical spread of the fitness (its standard deviation over the data),
                          // sets the temperature of the smooth relaxations in qLogEI and qPI
    // Reference below which UCB and EM are not worth anything: the weighted value of those (which
    // may be negative) is baseline + p (A - baseline). The lowest observed fitness by default.
    double baseline = 0.0;
    double beta = 4.0;  // UCB exploration weight, A = mu + sqrt(beta) sigma
    PointWeights weights;
};

}  // namespace alignd::acquisition
