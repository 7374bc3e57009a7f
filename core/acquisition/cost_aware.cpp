#include "core/acquisition/cost_aware.h"

#include <cmath>

#include "core/error.h"

namespace alignd::acquisition {

CostAwareAcquisition::CostAwareAcquisition(std::shared_ptr<const Acquisition> inner,
                                           routing::MotionModel motion, Eigen::VectorXd current,
                                           Eigen::VectorXd scale, double time_offset)
    : inner_(std::move(inner)),
      motion_(std::move(motion)),
      current_(std::move(current)),
      scale_(std::move(scale)),
      time_offset_(time_offset) {
    if (!inner_) throw InvalidInput("cost-aware acquisition needs an inner acquisition");
    if (motion_.dim() != inner_->dim() || current_.size() != inner_->dim() || scale_.size() != inner_->dim())
        throw InvalidInput(
            "cost-aware acquisition: motion model, position and scale must match the dimension");
    if (!(time_offset_ > 0.0)) throw InvalidInput("cost-aware acquisition: time offset must be positive");
}

double CostAwareAcquisition::travel_time(const Eigen::RowVectorXd& x, Eigen::RowVectorXd* dt) const {
    const int d = dim();
    double travel = 0.0, settle = 0.0;
    int slowest = -1;
    double slope = 0.0;
    for (int i = 0; i < d; ++i) {
        const double delta = (x(i) - current_(i)) * scale_(i);
        const double D = std::abs(delta);
        if (D == 0.0) continue;
        double dtd = 0.0;
        const double t = routing::axis_move_time(D, motion_.speed(i), motion_.acceleration(i), &dtd);
        if (t > travel) {
            travel = t;
            slowest = i;
            slope = dtd * (delta > 0 ? 1.0 : -1.0) * scale_(i);
        }
        settle = std::max(settle, motion_.settle(i));
    }
    if (dt) {
        dt->setZero(d);
        if (slowest >= 0) (*dt)(slowest) = slope;  // the settle term is piecewise constant
    }
    return travel + settle;
}

double CostAwareAcquisition::value(const Eigen::MatrixXd& X, Eigen::MatrixXd* gradient) const {
    if (X.rows() != 1) throw InvalidInput("cost-aware acquisition scores one point at a time");
    Eigen::MatrixXd g;
    const double a = inner_->value(X, gradient ? &g : nullptr);
    Eigen::RowVectorXd dt;
    const double t = travel_time(X.row(0), gradient ? &dt : nullptr) + time_offset_;
    if (log_space()) {
        if (gradient) *gradient = g - dt / t;
        return a - std::log(t);
    }
    if (gradient) *gradient = g / t - (a / (t * t)) * dt;
    return a / t;
}

}  // namespace alignd::acquisition
