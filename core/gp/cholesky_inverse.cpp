#include "core/gp/cholesky_inverse.h"

namespace alignd::gp {

namespace {

constexpr Eigen::Index kBase = 16;  // below this, plain triangular solves and products

using Block = Eigen::Ref<Eigen::MatrixXd>;

// In place: lower-triangular A -> A^-1 (lower; the strict upper part is left as it was). With
// A = [[P, 0], [Q, R]], A^-1 = [[P^-1, 0], [-R^-1 Q P^-1, R^-1]].
void invert_lower(Block A) {
    const Eigen::Index n = A.rows();
    if (n <= kBase) {
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kBase, kBase> I =
            Eigen::MatrixXd::Identity(n, n);
        A.triangularView<Eigen::Lower>().solveInPlace(I);
        A.triangularView<Eigen::Lower>() = I;
        return;
    }
    const Eigen::Index n1 = n / 2, n2 = n - n1;
    auto P = A.topLeftCorner(n1, n1);
    auto Q = A.bottomLeftCorner(n2, n1);
    auto R = A.bottomRightCorner(n2, n2);
    P.triangularView<Eigen::Lower>().solveInPlace<Eigen::OnTheRight>(Q);  // Q P^-1
    R.triangularView<Eigen::Lower>().solveInPlace(Q);                     // R^-1 Q P^-1
    Q = -Q;
    invert_lower(P);
    invert_lower(R);
}

// M (lower triangle) = A^T A for lower-triangular A. With A = [[P, 0], [Q, R]]:
// A^T A = [[P^T P + Q^T Q, Q^T R], [R^T Q, R^T R]].
void lower_gram(const Eigen::Ref<const Eigen::MatrixXd>& A, Block M) {
    const Eigen::Index n = A.rows();
    if (n <= kBase) {
        const Eigen::MatrixXd T = A.triangularView<Eigen::Lower>();
        M.triangularView<Eigen::Lower>() = T.transpose() * T;
        return;
    }
    const Eigen::Index n1 = n / 2, n2 = n - n1;
    const auto Q = A.bottomLeftCorner(n2, n1);
    const auto R = A.bottomRightCorner(n2, n2);
    lower_gram(A.topLeftCorner(n1, n1), M.topLeftCorner(n1, n1));
    M.topLeftCorner(n1, n1).selfadjointView<Eigen::Lower>().rankUpdate(Q.transpose());
    M.bottomLeftCorner(n2, n1).noalias() = R.transpose().triangularView<Eigen::Upper>() * Q;
    lower_gram(R, M.bottomRightCorner(n2, n2));
}

}  // namespace

void cholesky_inverse(const Eigen::MatrixXd& L, Eigen::MatrixXd& Kinv, Eigen::MatrixXd& scratch) {
    const Eigen::Index n = L.rows();
    scratch = L;
    invert_lower(scratch);
    Kinv.resize(n, n);
    lower_gram(scratch, Kinv);
    Kinv.triangularView<Eigen::StrictlyUpper>() = Kinv.transpose();
}

}  // namespace alignd::gp
