// Raw DOF values <-> the normalized search domain [0,1]^d, from each DOF's search bounds.
#pragma once

#include <Eigen/Dense>

namespace alignd::gp {

class InputNormalizer {
public:
    // Throws InvalidInput (naming the dimension) unless lower_i < upper_i, both finite.
    InputNormalizer(Eigen::VectorXd lower, Eigen::VectorXd upper);

    int dim() const { return static_cast<int>(lower_.size()); }
    const Eigen::VectorXd& lower() const { return lower_; }
    const Eigen::VectorXd& upper() const { return upper_; }

    // u = (x - lower) / (upper - lower), row by row (rows are points). Not clipped.
    Eigen::MatrixXd to_unit(const Eigen::MatrixXd& raw) const;
    Eigen::MatrixXd from_unit(const Eigen::MatrixXd& unit) const;
    Eigen::VectorXd to_unit(const Eigen::VectorXd& raw) const;
    Eigen::VectorXd from_unit(const Eigen::VectorXd& unit) const;
    // d raw_j / d unit_j (the chain-rule factor for gradients in raw units).
    Eigen::VectorXd scale() const { return upper_ - lower_; }

private:
    Eigen::VectorXd lower_, upper_;
};

}  // namespace alignd::gp
