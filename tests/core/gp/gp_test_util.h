// Shared helpers for the GP tests.
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "core/gp/gp.h"

namespace alignd::test {

// Central finite differences of the log marginal likelihood in the hyperparameter vector.
inline Eigen::VectorXd lml_finite_differences(gp::GaussianProcess model, double h = 1e-5) {
    const Eigen::VectorXd theta = model.hyperparameters();
    Eigen::VectorXd fd(theta.size());
    for (Eigen::Index i = 0; i < theta.size(); ++i) {
        Eigen::VectorXd tp = theta, tm = theta;
        tp(i) += h;
        tm(i) -= h;
        model.set_hyperparameters(tp);
        const double fp = model.log_marginal_likelihood();
        model.set_hyperparameters(tm);
        const double fm = model.log_marginal_likelihood();
        fd(i) = (fp - fm) / (2 * h);
    }
    return fd;
}

}  // namespace alignd::test
