// A Monte-Carlo acquisition with some points of the batch already chosen ("pending"): the value of
// new points X is the joint value of [pending; X], so a point that duplicates a pending one adds
// nothing (BoTorch's X_pending, used by its sequential greedy optimize_acqf).
#pragma once

#include <memory>

#include "core/acquisition/acquisition.h"

namespace alignd::acquisition {

class PendingPointsAcquisition : public Acquisition {
public:
    PendingPointsAcquisition(std::shared_ptr<const Acquisition> joint, Eigen::MatrixXd pending);
    int dim() const override { return joint_->dim(); }
    int max_batch() const override { return joint_->max_batch() - static_cast<int>(pending_.rows()); }
    bool log_space() const override { return joint_->log_space(); }
    double value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient = nullptr) const override;

private:
    std::shared_ptr<const Acquisition> joint_;
    Eigen::MatrixXd pending_;
};

}  // namespace alignd::acquisition
