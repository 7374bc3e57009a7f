#include "core/acquisition/acquisition.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace alignd::acquisition {

Eigen::VectorXd Acquisition::values(const Eigen::MatrixXd& candidates, int q) const {
    if (q < 1 || candidates.rows() % q != 0)
        throw InvalidInput("acquisition values(): " + std::to_string(candidates.rows()) +
                           " candidate rows do not form batches of q = " + std::to_string(q));
    const int n = static_cast<int>(candidates.rows()) / q;
    Eigen::VectorXd out(n);
    for (int i = 0; i < n; ++i) out(i) = value(candidates.middleRows(i * q, q));
    return out;
}

PointWeights::PointWeights(std::vector<std::shared_ptr<const ValidityModel>> models)
    : models_(std::move(models)) {}

Eigen::VectorXd PointWeights::log_weights(const Eigen::MatrixXd& X, Eigen::MatrixXd* dlog) const {
    const auto q = X.rows();
    Eigen::VectorXd lw = Eigen::VectorXd::Zero(q);
    if (dlog) dlog->setZero(q, X.cols());
    constexpr double p_floor = 1e-300;  // log 0 would make the whole batch -inf with no gradient
    for (const auto& m : models_) {
        Eigen::MatrixXd dp;
        const Eigen::VectorXd p = m->probability_valid(X, dlog ? &dp : nullptr);
        for (Eigen::Index i = 0; i < q; ++i) {
            const double pi = std::max(p(i), p_floor);
            lw(i) += std::log(pi);
            if (dlog && p(i) > p_floor) dlog->row(i) += dp.row(i) / pi;
        }
    }
    return lw;
}

}  // namespace alignd::acquisition
