#include "mpc/qp_structure.h"

#include <cmath>

#include "common/error.h"

namespace slb::mpc {

QpStructure::QpStructure(int horizon, double dt_s) : n_(horizon), dt_(dt_s) {
  SLB_DEMAND(horizon >= 1 && dt_s > 0.0, "QpStructure needs N >= 1 and dt > 0");
  const int n = n_;
  cq_ = Eigen::MatrixXd::Zero(n, n);
  cv_ = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i <= k; ++i) {
      cq_(k, i) = dt_ * dt_ * (k - i + 0.5);
      cv_(k, i) = dt_;
    }
  }
  cq_t_cq_ = cq_.transpose() * cq_;
  cv_t_cv_ = cv_.transpose() * cv_;
  Eigen::MatrixXd d = Eigen::MatrixXd::Identity(n, n);
  for (int k = 1; k < n; ++k) d(k, k - 1) = -1.0;
  d_t_d_ = d.transpose() * d;
  row_norm_.resize(12 * n);
  for (int k = 0; k < n; ++k) {
    const double nq = cq_.row(k).norm();
    const double nv = cv_.row(k).norm();
    for (int j = 0; j < 4; ++j) {
      row_norm_(4 * k + j) = nq;
      row_norm_(4 * n + 4 * k + j) = nv;
      row_norm_(8 * n + 4 * k + j) = 1.0;
    }
  }
}

void QpStructure::MultiplyA(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> ax) const {
  // qd-part: running sum s_k = sum_{i<=k} u_i; q-part: q_k = q_{k-1} + dt * (s_{k-1}) * dt + dt^2/2 u_k
  // i.e. Cq x at k = dt^2 * sum_{i<=k} (k - i + 1/2) u_i = c_{k-1} + dt^2 (s_{k-1} + u_k / 2).
  const int n = n_;
  const double dt2 = dt_ * dt_;
  for (int j = 0; j < 4; ++j) {
    double s_prev = 0.0, c_prev = 0.0;
    for (int k = 0; k < n; ++k) {
      const double u = x(4 * k + j);
      const double c = c_prev + dt2 * (s_prev + 0.5 * u);
      const double s = s_prev + u;
      ax(4 * k + j) = c;
      ax(4 * n + 4 * k + j) = dt_ * s;
      ax(8 * n + 4 * k + j) = u;
      c_prev = c;
      s_prev = s;
    }
  }
}

void QpStructure::MultiplyAt(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> out) const {
  // (Cq' yq)_i = dt^2 sum_{k>=i} (k - i + 1/2) yq_k, (Cv' yv)_i = dt sum_{k>=i} yv_k: backward sums.
  // With S_i = sum_{k>=i} yq_k and T_i = sum_{k>=i} (k - i) yq_k: T_i = T_{i+1} + S_{i+1}.
  const int n = n_;
  const double dt2 = dt_ * dt_;
  for (int j = 0; j < 4; ++j) {
    double s_q = 0.0, t_q = 0.0, s_v = 0.0;
    for (int i = n - 1; i >= 0; --i) {
      t_q += s_q;  // now T_i (uses S_{i+1})
      s_q += y(4 * i + j);
      s_v += y(4 * n + 4 * i + j);
      out(4 * i + j) = dt2 * (t_q + 0.5 * s_q) + dt_ * s_v + y(8 * n + 4 * i + j);
    }
  }
}

void QpStructure::MultiplyP(const Eigen::Matrix4d& mp, const Eigen::Matrix4d& mv, const Eigen::Vector4d& mr,
                            const Eigen::Vector4d& mw, const Eigen::Ref<const Eigen::VectorXd>& x,
                            Eigen::Ref<Eigen::VectorXd> work, Eigen::Ref<Eigen::VectorXd> out) const {
  const int n = n_;
  MultiplyA(x, work);  // [kron(Cq, I4) x; kron(Cv, I4) x; x]
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector4d q = work.segment<4>(4 * k), v = work.segment<4>(4 * n + 4 * k);
    work.segment<4>(4 * k).noalias() = mp * q;
    work.segment<4>(4 * n + 4 * k).noalias() = mv * v;
    work.segment<4>(8 * n + 4 * k) = mr.cwiseProduct(x.segment<4>(4 * k));
  }
  MultiplyAt(work, out);
  for (int k = 0; k < n; ++k) {  // (D'D u)_k = 2 u_k - u_{k-1} - u_{k+1}, last row u_k - u_{k-1}
    Eigen::Vector4d d = x.segment<4>(4 * k);
    if (k > 0) d -= x.segment<4>(4 * (k - 1));
    if (k + 1 < n) d += x.segment<4>(4 * k) - x.segment<4>(4 * (k + 1));
    out.segment<4>(4 * k) += mw.cwiseProduct(d);
  }
}

double QpStructure::RowDot(int r, const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const int n = n_;
  const int block = r / (4 * n);
  const int k = (r % (4 * n)) / 4;
  const int j = r % 4;
  if (block == 2) return x(4 * k + j);
  double sum = 0.0;
  if (block == 1) {
    for (int i = 0; i <= k; ++i) sum += x(4 * i + j);
    return dt_ * sum;
  }
  for (int i = 0; i <= k; ++i) sum += (k - i + 0.5) * x(4 * i + j);
  return dt_ * dt_ * sum;
}

void QpStructure::AddRow(int r, double scale, Eigen::Ref<Eigen::VectorXd> out) const {
  const int n = n_;
  const int block = r / (4 * n);
  const int k = (r % (4 * n)) / 4;
  const int j = r % 4;
  if (block == 2) {
    out(4 * k + j) += scale;
  } else if (block == 1) {
    for (int i = 0; i <= k; ++i) out(4 * i + j) += scale * dt_;
  } else {
    for (int i = 0; i <= k; ++i) out(4 * i + j) += scale * dt_ * dt_ * (k - i + 0.5);
  }
}

}  // namespace slb::mpc
