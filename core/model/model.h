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
    virtual Eigen::VectorXd probability_valid(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient = nullptr) const = 0;
};

}  // namespace alignd
