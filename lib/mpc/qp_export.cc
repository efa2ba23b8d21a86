#include "mpc/qp_export.h"

namespace slb::mpc {

StandardQp ExportStandardQp(const Mpc& mpc) {
  const QpStructure& s = mpc.structure();
  const int na = s.num_variables(), ma = s.num_constraints();
  StandardQp out;
  out.n = na * mpc.num_arms();
  out.m = ma * mpc.num_arms();
  out.q.resize(out.n);
  out.x.resize(out.n);
  out.l.resize(out.m);
  out.u.resize(out.m);
  out.y.resize(out.m);
  Eigen::VectorXd row(na);
  for (int a = 0; a < mpc.num_arms(); ++a) {
    const ArmQp& qp = mpc.qp(a);
    const Eigen::MatrixXd p = DenseHessian(s, qp);
    const int xo = a * na, co = a * ma;
    for (int j = 0; j < na; ++j) {
      for (int i = 0; i <= j; ++i) {
        if (p(i, j) == 0.0) continue;
        out.p_upper.i.push_back(xo + i);
        out.p_upper.j.push_back(xo + j);
        out.p_upper.v.push_back(p(i, j));
      }
    }
    for (int r = 0; r < ma; ++r) {
      row.setZero();
      s.AddRow(r, 1.0, row);
      for (int j = 0; j < na; ++j) {
        if (row(j) == 0.0) continue;
        out.a.i.push_back(co + r);
        out.a.j.push_back(xo + j);
        out.a.v.push_back(row(j));
      }
    }
    out.q.segment(xo, na) = qp.g;
    out.l.segment(co, ma) = qp.lo;
    out.u.segment(co, ma) = qp.hi;
    out.x.segment(xo, na) = mpc.solver(a).x();
    out.y.segment(co, ma) = mpc.solver(a).y();
    out.solve_us += mpc.output().arms[a].result.solve_us;
  }
  return out;
}

Eigen::MatrixXd DenseSymmetric(const Triplets& upper, int n) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(n, n);
  for (size_t k = 0; k < upper.v.size(); ++k) {
    p(upper.i[k], upper.j[k]) = upper.v[k];
    p(upper.j[k], upper.i[k]) = upper.v[k];
  }
  return p;
}

Eigen::MatrixXd Dense(const Triplets& t, int rows, int cols) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, cols);
  for (size_t k = 0; k < t.v.size(); ++k) a(t.i[k], t.j[k]) += t.v[k];
  return a;
}

}  // namespace slb::mpc
