#include "mpc/condensing.h"

#include "common/error.h"

namespace slb::mpc {

Eigen::MatrixXd DenseHessian(const QpStructure& s, const ArmQp& qp) {
  if (qp.p.size() > 0) return qp.p;
  const int n = s.horizon();
  Eigen::MatrixXd p(4 * n, 4 * n);
  for (int l = 0; l < n; ++l)
    for (int i = 0; i < n; ++i) {
      Eigen::Matrix4d b = s.pos_factor()(i, l) * qp.mp + s.vel_factor()(i, l) * qp.mv;
      b.diagonal() += s.jerk_factor()(i, l) * qp.mw;
      if (i == l) b.diagonal() += qp.mr;
      p.block<4, 4>(4 * i, 4 * l) = b;
    }
  return p;
}

void ArmQpBuilder::Setup(const QpStructure* structure) {
  SLB_DEMAND(structure != nullptr, "builder needs a structure");
  s_ = structure;
  const int n = structure->horizon();
  ep_.setZero(6, n);
  ev_.setZero(6, n);
}

void ArmQpBuilder::Build(const ArmInput& in, const StageWeights& w, const MpcConfig& limits, ArmQp* qp) {
  const int n = s_->horizon();
  const double dt = s_->dt();
  SLB_DEMAND(in.reference.cols() == n, "reference must have N columns");
  SLB_DEMAND(qp->g.size() == 4 * n, "qp not sized for this structure");
  const Jacobian& jac = in.jacobian;
  Vector6 qp_diag, qv_diag;
  qp_diag << w.q_diag.segment<3>(0), w.q_diag.segment<3>(6);
  qv_diag << w.q_diag.segment<3>(3), w.q_diag.segment<3>(9);

  // 4x4 Kronecker factors of P.
  const Eigen::Matrix4d mp = 2.0 * jac.transpose() * qp_diag.asDiagonal() * jac;
  const Eigen::Matrix4d mv = 2.0 * jac.transpose() * qv_diag.asDiagonal() * jac;
  const Eigen::Vector4d mr = 2.0 * w.r_diag;
  const Eigen::Vector4d mw = 2.0 * w.w_diag / (dt * dt);
  qp->structured = true;
  qp->mp = mp;
  qp->mv = mv;
  qp->mr = mr;
  qp->mw = mw;
  if (qp->p.size() > 0) BuildDenseHessian(qp);

  // Linear term and constant.
  LinearTermAndBounds(in, w, limits, qp_diag, qv_diag, qp);
}

void ArmQpBuilder::BuildDenseHessian(ArmQp* qp) const {
  const int n = s_->horizon();
  const Eigen::Matrix4d& mp = qp->mp;
  const Eigen::Matrix4d& mv = qp->mv;
  const Eigen::Vector4d& mr = qp->mr;
  const Eigen::Vector4d& mw = qp->mw;
  const Eigen::MatrixXd& apos = s_->pos_factor();
  const Eigen::MatrixXd& avel = s_->vel_factor();
  const Eigen::MatrixXd& ajerk = s_->jerk_factor();
  for (int l = 0; l < n; ++l) {
    for (int i = 0; i <= l; ++i) {
      Eigen::Matrix4d b = apos(i, l) * mp + avel(i, l) * mv;
      const double jk = ajerk(i, l);
      if (jk != 0.0) b.diagonal() += jk * mw;
      if (i == l) b.diagonal() += mr;
      qp->p.block<4, 4>(4 * i, 4 * l) = b;
      if (i != l) qp->p.block<4, 4>(4 * l, 4 * i) = b.transpose();
    }
  }
}

void ArmQpBuilder::LinearTermAndBounds(const ArmInput& in, const StageWeights& w, const MpcConfig& limits,
                                       const Vector6& qp_diag, const Vector6& qv_diag, ArmQp* qp) {
  const int n = s_->horizon();
  const double dt = s_->dt();
  const Jacobian& jac = in.jacobian;
  const Vector6 j_qd = jac * in.qd_rad_s;
  double constant = 0.0;
  for (int k = 0; k < n; ++k) {
    const auto r = in.reference.col(k);
    Vector6 rp, rv;
    rp << r.segment<3>(0), r.segment<3>(6);
    rv << r.segment<3>(3), r.segment<3>(9);
    const Vector6 ep = in.p0_m + ((k + 1) * dt) * j_qd - rp;
    const Vector6 ev = j_qd - rv;
    ep_.col(k) = qp_diag.cwiseProduct(ep);
    ev_.col(k) = qv_diag.cwiseProduct(ev);
    constant += ep.dot(ep_.col(k)) + ev.dot(ev_.col(k));
  }
  // g_i = 2 J' (Cq' Gp + Cv' Gv)_i by backward sums (O(N)): with S_i = sum_{k>=i} Gp_k and
  // T_i = sum_{k>=i} (k - i) Gp_k = T_{i+1} + S_{i+1}, (Cq'Gp)_i = dt^2 (T_i + S_i / 2) and
  // (Cv'Gv)_i = dt sum_{k>=i} Gv_k.
  Vector6 sum_p = Vector6::Zero(), tri_p = Vector6::Zero(), sum_v = Vector6::Zero();
  for (int i = n - 1; i >= 0; --i) {
    tri_p += sum_p;
    sum_p += ep_.col(i);
    sum_v += ev_.col(i);
    const Vector6 h = (dt * dt) * (tri_p + 0.5 * sum_p) + dt * sum_v;
    qp->g.segment<4>(4 * i).noalias() = 2.0 * jac.transpose() * h;
  }
  const Eigen::Vector4d wu = w.w_diag.cwiseProduct(in.u_prev_rad_s2) / (dt * dt);
  qp->g.segment<4>(0) -= 2.0 * wu;
  constant += in.u_prev_rad_s2.dot(wu);
  qp->constant = constant;

  // Bounds shifted by the free response.
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < kJoints; ++j) {
      const double q_free = in.q_rad(j) + (k + 1) * dt * in.qd_rad_s(j);
      qp->lo(4 * k + j) = limits.q_min_rad(j) - q_free;
      qp->hi(4 * k + j) = limits.q_max_rad(j) - q_free;
      qp->lo(4 * n + 4 * k + j) = -limits.qd_max_rad_s(j) - in.qd_rad_s(j);
      qp->hi(4 * n + 4 * k + j) = limits.qd_max_rad_s(j) - in.qd_rad_s(j);
      qp->lo(8 * n + 4 * k + j) = -limits.u_max_rad_s2(j);
      qp->hi(8 * n + 4 * k + j) = limits.u_max_rad_s2(j);
    }
  }
}

}  // namespace slb::mpc
