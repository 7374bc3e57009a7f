// Cost-aware acquisition: expected improvement per second of travel (Snoek et al. 2012, Sec. 3.2),
// with the travel time of paper section 4.3 (core/routing/move_time.h) from the current position.
// A(x) = EI(x) / (t(x) + t0), or log EI(x) - log(t(x) + t0) for log-space functions; t0 > 0 keeps
// the current position itself from winning by a division by zero.
#pragma once

#include <memory>

#include "core/acquisition/acquisition.h"
#include "core/routing/move_time.h"

namespace alignd::acquisition {

class CostAwareAcquisition : public Acquisition {
public:
    // `current` is in the normalized domain; `scale` (EGU per normalized unit, per dimension) maps
    // normalized distances to motor distances.
    CostAwareAcquisition(std::shared_ptr<const Acquisition> inner, routing::MotionModel motion,
                         Eigen::VectorXd current, Eigen::VectorXd scale, double time_offset = 0.1);
    int dim() const override { return inner_->dim(); }
    int max_batch() const override { return 1; }
    bool log_space() const override { return inner_->log_space(); }
    double value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient = nullptr) const override;

    // Move time (s) from the current position to x (normalized), with d t / d x when not null.
    double travel_time(const Eigen::RowVectorXd& x, Eigen::RowVectorXd* dt = nullptr) const;

private:
    std::shared_ptr<const Acquisition> inner_;
    routing::MotionModel motion_;
    Eigen::VectorXd current_, scale_;
    double time_offset_;
};

}  // namespace alignd::acquisition
