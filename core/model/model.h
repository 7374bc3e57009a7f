// The small interface every surrogate of one output implements (an exact GP, later perhaps a
// sparse one). Acquisition functions and the composite objective see only this.
#pragma once

#include <Eigen/Dense>

#include "core/model/posterior.h"

namespace alignd {

class Model {
public:
    virtual ~Model() = default;
    virtual int dim() const = 0;
    // Number of observations conditioned on.
    virtual int num_observations() const = 0;
    // Joint posterior of f at the rows of X (q x d, normalized inputs in [0,1]^d).
    virtual Posterior posterior(const Eigen::MatrixXd& X, bool with_gradient = false) const = 0;
    // Marginal posterior at the rows of X. The default goes through posterior() one point at a
    // time; models override it with a batched computation.
    virtual MarginalPosterior marginal_posterior(const Eigen::MatrixXd& X, bool with_gradient = false) const {
        MarginalPosterior m;
        const auto q = X.rows();
        m.mean.resize(q);
        m.variance.resize(q);
        if (with_gradient) {
            m.dmean.resize(q, X.cols());
            m.dvariance.resize(q, X.cols());
        }
        for (Eigen::Index i = 0; i < q; ++i) {
            const Posterior p = posterior(X.row(i), with_gradient);
            m.mean(i) = p.mean(0);
            m.variance(i) = p.covariance(0, 0);
            if (with_gradient) {
                m.dmean.row(i) = p.dmean.row(0);
                for (Eigen::Index j = 0; j < X.cols(); ++j) m.dvariance(i, j) = p.dcovariance[j](0, 0);
            }
        }
        return m;
    }
    // Learned homoskedastic observation-noise variance, in output units squared.
    virtual double noise_variance() const = 0;
};

// The validity classifier's face to acquisition: probability that a reading at x is valid.
class ValidityModel {
public:
    virtual ~ValidityModel() = default;
    virtual int dim() const = 0;
    // p(valid | x_i) for each row of X (normalized inputs). When `gradient` is not null it is resized
    // to q x d and filled with d p(x_i) / d x_{i,j}.
    virtual Eigen::VectorXd probability_valid(const Eigen::MatrixXd& X,
                                              Eigen::MatrixXd* gradient = nullptr) const = 0;
};

}  // namespace alignd
