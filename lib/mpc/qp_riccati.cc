#include "mpc/qp_riccati.h"

#include <Eigen/Cholesky>

#include "common/error.h"

namespace slb::mpc {

using Mat12 = Eigen::Matrix<double, 12, 12>;
using Vec12 = Eigen::Matrix<double, 12, 1>;

namespace {

// B <- L^{-1} B for a 4x4 lower-triangular L, written out (Eigen's generic triangular solver is
// slow for these tiny fixed sizes).
template <typename Derived>
void LowerSolve4(const Eigen::Matrix4d& l, Eigen::MatrixBase<Derived>& b) {
  b.row(0) /= l(0, 0);
  b.row(1) = (b.row(1) - l(1, 0) * b.row(0)) / l(1, 1);
  b.row(2) = (b.row(2) - l(2, 0) * b.row(0) - l(2, 1) * b.row(1)) / l(2, 2);
  b.row(3) = (b.row(3) - l(3, 0) * b.row(0) - l(3, 1) * b.row(1) - l(3, 2) * b.row(2)) / l(3, 3);
}

// b <- L^{-T} b.
void UpperSolve4(const Eigen::Matrix4d& l, Eigen::Vector4d& b) {
  b(3) /= l(3, 3);
  b(2) = (b(2) - l(3, 2) * b(3)) / l(2, 2);
  b(1) = (b(1) - l(2, 1) * b(2) - l(3, 1) * b(3)) / l(1, 1);
  b(0) = (b(0) - l(1, 0) * b(1) - l(2, 0) * b(2) - l(3, 0) * b(3)) / l(0, 0);
}

}  // namespace

void RiccatiFactor::Setup(int horizon, double dt_s) {
  SLB_DEMAND(horizon >= 1 && dt_s > 0.0, "RiccatiFactor needs N >= 1 and dt > 0");
  n_ = horizon;
  dt_ = dt_s;
  c_.assign(horizon, Eigen::Matrix4d::Identity());
  y_.assign(horizon, Mat4x12::Zero());
}

bool RiccatiFactor::Factorize(const Eigen::Matrix4d& mp, const Eigen::Matrix4d& mv, const Eigen::Vector4d& mr,
                              const Eigen::Vector4d& mw) {
  const double b1 = 0.5 * dt_ * dt_, b2 = dt_;
  Mat12 p = Mat12::Zero();  // P_N: tracking of the last state
  p.block<4, 4>(0, 0) = mp;
  p.block<4, 4>(4, 4) = mv;
  for (int k = n_ - 1; k >= 0; --k) {
    const Mat4x12 btp = b1 * p.topRows<4>() + b2 * p.middleRows<4>(4) + p.bottomRows<4>();  // B'P
    Eigen::Matrix4d huu = b1 * btp.leftCols<4>() + b2 * btp.middleCols<4>(4) + btp.rightCols<4>();
    huu.diagonal() += mr + mw;
    Mat4x12 hus;  // B'P A - [0 0 Mw]
    hus.leftCols<4>() = btp.leftCols<4>();
    hus.middleCols<4>(4) = dt_ * btp.leftCols<4>() + btp.middleCols<4>(4);
    hus.rightCols<4>() = -Eigen::Matrix4d(mw.asDiagonal());
    const Eigen::LLT<Eigen::Matrix4d> chol(huu);
    if (chol.info() != Eigen::Success) return false;
    c_[k] = chol.matrixL();
    y_[k] = hus;
    LowerSolve4(c_[k], y_[k]);
    if (k == 0) break;  // s_0 = 0: P_0 is never used
    // P_k = A'P A + diag(Mp, Mv, Mw) - Y'Y, in place (A'PA only mixes the q and qd blocks).
    const Eigen::Matrix4d pqq = p.block<4, 4>(0, 0), pqv = p.block<4, 4>(0, 4);
    p.block<4, 4>(4, 4) += dt_ * dt_ * pqq + dt_ * (pqv + pqv.transpose()) + mv;
    p.block<4, 4>(0, 4) += dt_ * pqq;
    p.block<4, 4>(4, 0) = p.block<4, 4>(0, 4).transpose();
    p.block<4, 4>(0, 0) += mp;
    p.block<8, 4>(0, 8).setZero();
    p.block<4, 8>(8, 0).setZero();
    p.block<4, 4>(8, 8) = Eigen::Matrix4d(mw.asDiagonal());
    p.noalias() -= y_[k].transpose() * y_[k];
  }
  return true;
}

void RiccatiFactor::ApplyM(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> w,
                          int last_stage) const {
  const double b1 = 0.5 * dt_ * dt_, b2 = dt_;
  // Stages after last_stage: b = 0 and p_N = 0 give hu = 0 and p = 0 all the way down to it.
  if (last_stage < n_ - 1) w.tail(4 * (n_ - 1 - last_stage)).setZero();
  Vec12 p = Vec12::Zero();
  for (int k = last_stage; k >= 0; --k) {
    Eigen::Vector4d hu = b1 * p.head<4>() + b2 * p.segment<4>(4) + p.tail<4>() + b.segment<4>(4 * k);
    LowerSolve4(c_[k], hu);
    w.segment<4>(4 * k) = hu;
    Vec12 pn;
    pn.head<4>() = p.head<4>();
    pn.segment<4>(4) = dt_ * p.head<4>() + p.segment<4>(4);
    pn.tail<4>().setZero();
    pn.noalias() -= y_[k].transpose() * hu;
    p = pn;
  }
}

void RiccatiFactor::ApplyMt(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> x) const {
  const double b1 = 0.5 * dt_ * dt_;
  Vec12 s = Vec12::Zero();
  for (int k = 0; k < n_; ++k) {
    Eigen::Vector4d u = v.segment<4>(4 * k);
    u.noalias() -= y_[k] * s;
    UpperSolve4(c_[k], u);
    x.segment<4>(4 * k) = u;
    s.head<4>() += dt_ * s.segment<4>(4) + b1 * u;
    s.segment<4>(4) += dt_ * u;
    s.tail<4>() = u;
  }
}

}  // namespace slb::mpc
