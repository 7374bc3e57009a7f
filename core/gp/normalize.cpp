#include "core/gp/normalize.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace alignd::gp {

InputNormalizer::InputNormalizer(Eigen::VectorXd lower, Eigen::VectorXd upper)
    : lower_(std::move(lower)), upper_(std::move(upper)) {
    if (lower_.size() != upper_.size() || lower_.size() == 0)
        throw InvalidInput("input normalizer: " + std::to_string(lower_.size()) + " lower and " +
                           std::to_string(upper_.size()) + " upper bounds");
    for (Eigen::Index i = 0; i < lower_.size(); ++i)
        if (!std::isfinite(lower_(i)) || !std::isfinite(upper_(i)) || !(lower_(i) < upper_(i)))
            throw InvalidInput("input normalizer: dimension " + std::to_string(i) + " has bounds [" +
                               std::to_string(lower_(i)) + ", " + std::to_string(upper_(i)) +
                               "]; need finite lower < upper");
}

Eigen::MatrixXd InputNormalizer::to_unit(const Eigen::MatrixXd& raw) const {
    if (raw.cols() != lower_.size())
        throw InvalidInput("input normalizer: points have " + std::to_string(raw.cols()) +
                           " columns, expected " + std::to_string(lower_.size()));
    return (raw.rowwise() - lower_.transpose()).array().rowwise() / scale().transpose().array();
}

Eigen::MatrixXd InputNormalizer::from_unit(const Eigen::MatrixXd& unit) const {
    if (unit.cols() != lower_.size())
        throw InvalidInput("input normalizer: points have " + std::to_string(unit.cols()) +
                           " columns, expected " + std::to_string(lower_.size()));
    return (unit.array().rowwise() * scale().transpose().array()).matrix().rowwise() + lower_.transpose();
}

Eigen::VectorXd InputNormalizer::to_unit(const Eigen::VectorXd& raw) const {
    return to_unit(Eigen::MatrixXd(raw.transpose())).transpose();
}

Eigen::VectorXd InputNormalizer::from_unit(const Eigen::VectorXd& unit) const {
    return from_unit(Eigen::MatrixXd(unit.transpose())).transpose();
}

}  // namespace alignd::gp
