#include "core/acquisition/pending.h"

#include "core/error.h"

namespace alignd::acquisition {

PendingPointsAcquisition::PendingPointsAcquisition(std::shared_ptr<const Acquisition> joint,
                                                   Eigen::MatrixXd pending)
    : joint_(std::move(joint)), pending_(std::move(pending)) {
    if (!joint_) throw InvalidInput("pending-points acquisition needs a joint acquisition");
    if (pending_.cols() != joint_->dim() || pending_.rows() >= joint_->max_batch())
        throw InvalidInput("pending points leave no room in a batch of at most " +
                           std::to_string(joint_->max_batch()) + " points");
}

double PendingPointsAcquisition::value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient) const {
    Eigen::MatrixXd all(pending_.rows() + X.rows(), X.cols());
    all << pending_, X;
    if (!gradient) return joint_->value(all);
    Eigen::MatrixXd g;
    const double v = joint_->value(all, &g);
    *gradient = g.bottomRows(X.rows());
    return v;
}

}  // namespace alignd::acquisition
