// An outcome constraint lower <= g(x) <= upper on a modelled output g (either bound may be
// infinite): its probability of feasibility P = Phi((upper - mu) / sigma) - Phi((lower - mu) / sigma)
// (Gardner et al. 2014) multiplies the acquisition, like the validity classifier does.
#pragma once

#include <memory>

#include "core/model/model.h"

namespace alignd::acquisition {

class OutcomeConstraint : public ValidityModel {
public:
    OutcomeConstraint(std::shared_ptr<const Model> model, double lower, double upper);
    int dim() const override { return model_->dim(); }
    Eigen::VectorXd probability_valid(const Eigen::MatrixXd& X,
                                      Eigen::MatrixXd* gradient = nullptr) const override;

private:
    std::shared_ptr<const Model> model_;
    double lower_, upper_;
};

}  // namespace alignd::acquisition
