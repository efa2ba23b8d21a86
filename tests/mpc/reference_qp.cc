#include "reference_qp.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <vector>

namespace slb::mpc::testing {

ReferenceQpResult SolveReferenceQp(const Eigen::MatrixXd& p, const Eigen::VectorXd& q, const Eigen::MatrixXd& a,
                                   const Eigen::VectorXd& l, const Eigen::VectorXd& u, double tol, int max_iter) {
  const int n = static_cast<int>(p.rows());
  // Inequalities G x <= h: one row per finite bound (upper: a, lower: -a).
  std::vector<int> row_of;
  std::vector<double> sign_of;
  for (int r = 0; r < a.rows(); ++r) {
    if (u(r) < 1e20) { row_of.push_back(r); sign_of.push_back(1.0); }
    if (l(r) > -1e20) { row_of.push_back(r); sign_of.push_back(-1.0); }
  }
  const int mi = static_cast<int>(row_of.size());
  Eigen::MatrixXd g(mi, n);
  Eigen::VectorXd h(mi);
  // Rows scaled to unit norm (the constraint set is unchanged; conditioning improves).
  Eigen::VectorXd row_scale(mi);
  for (int i = 0; i < mi; ++i) {
    row_scale(i) = 1.0 / a.row(row_of[i]).norm();
    g.row(i) = sign_of[i] * row_scale(i) * a.row(row_of[i]);
    h(i) = row_scale(i) * (sign_of[i] > 0 ? u(row_of[i]) : -l(row_of[i]));
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd s = (h - g * x).cwiseMax(1.0);
  Eigen::VectorXd z = Eigen::VectorXd::Ones(mi);
  const double scale = 1.0 + std::max(q.lpNorm<Eigen::Infinity>(), h.lpNorm<Eigen::Infinity>());
  ReferenceQpResult res;
  auto max_step = [](const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
    double alpha = 1.0;
    for (int i = 0; i < v.size(); ++i)
      if (dv(i) < 0.0) alpha = std::min(alpha, -v(i) / dv(i));
    return alpha;
  };
  bool stalled = false;
  double last_mu = 1e300;
  for (int it = 0; it < max_iter; ++it) {
    res.iterations = it;
    const Eigen::VectorXd rd = p * x + q + g.transpose() * z;
    const Eigen::VectorXd rp = g * x + s - h;
    const double mu = mi > 0 ? s.dot(z) / mi : 0.0;
    stalled = mu > 0.5 * last_mu;
    last_mu = mu;
    const double dscale = std::max({1.0, q.lpNorm<Eigen::Infinity>(), (p * x).lpNorm<Eigen::Infinity>(),
                                    (g.transpose() * z).lpNorm<Eigen::Infinity>()});
    if (mu < 1e-10 && it > 0 && stalled) {
      res.converged = true;  // accurate enough for the polish below
      break;
    }
    if (rd.lpNorm<Eigen::Infinity>() < tol * dscale && (mi == 0 || rp.lpNorm<Eigen::Infinity>() < tol * scale) &&
        mu < 1e-10) {
      res.converged = true;
      break;
    }
    const Eigen::VectorXd wdiag = z.cwiseQuotient(s);
    const Eigen::MatrixXd k = p + g.transpose() * wdiag.asDiagonal() * g;
    const Eigen::LLT<Eigen::MatrixXd> llt(k);
    auto solve = [&](const Eigen::VectorXd& rc, Eigen::VectorXd* dx, Eigen::VectorXd* ds, Eigen::VectorXd* dz) {
      // P dx + G'dz = -rd;  G dx + ds = -rp;  Z ds + S dz = -rc.
      const Eigen::VectorXd sinv_rc = rc.cwiseQuotient(s);
      *dx = llt.solve(-rd - g.transpose() * (wdiag.cwiseProduct(rp) - sinv_rc));
      *dz = wdiag.cwiseProduct(g * *dx + rp) - sinv_rc;
      *ds = -(rc + s.cwiseProduct(*dz)).cwiseQuotient(z);
    };
    Eigen::VectorXd dx, ds, dz;
    solve(s.cwiseProduct(z), &dx, &ds, &dz);  // affine predictor
    const double a_aff = std::min(max_step(s, ds), max_step(z, dz));
    const double mu_aff = mi > 0 ? (s + a_aff * ds).dot(z + a_aff * dz) / mi : 0.0;
    const double sigma = mu > 0 ? std::pow(mu_aff / mu, 3) : 0.0;
    const Eigen::VectorXd rc = s.cwiseProduct(z) + ds.cwiseProduct(dz) - Eigen::VectorXd::Constant(mi, sigma * mu);
    solve(rc, &dx, &ds, &dz);
    const double alpha = std::min(1.0, 0.995 * std::min(max_step(s, ds), max_step(z, dz)));
    x += alpha * dx;
    s += alpha * ds;
    z += alpha * dz;
  }
  if (!res.converged && mi > 0 && s.dot(z) / mi < 1e-8) res.converged = true;  // polish may still succeed
  res.x = x;
  res.y = Eigen::VectorXd::Zero(a.rows());
  for (int i = 0; i < mi; ++i) res.y(row_of[i]) += sign_of[i] * row_scale(i) * z(i);
  if (!res.converged) return res;

  // Polish: guess the active set from the interior point (three guesses: z_i > s_i, s_i small,
  // z_i not small), solve the equality-constrained KKT system [P G_W'; G_W 0][x; z_W] = [-q; h_W]
  // densely (full-pivot LU) and keep the first guess that is primal feasible with non-negative
  // multipliers (then it is the exact optimum).
  const double zmax = mi > 0 ? z.maxCoeff() : 0.0;
  for (int guess = 0; guess < 3 && !res.polished; ++guess) {
    std::vector<int> act;
    for (int i = 0; i < mi; ++i) {
      const bool on = guess == 0 ? z(i) > s(i) : guess == 1 ? s(i) < 1e-6 : z(i) > 1e-6 * zmax;
      if (on) act.push_back(i);
    }
    const int na = static_cast<int>(act.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + na, n + na);
    Eigen::VectorXd rhs(n + na);
    kkt.topLeftCorner(n, n) = p;
    rhs.head(n) = -q;
    for (int k = 0; k < na; ++k) {
      kkt.block(n + k, 0, 1, n) = g.row(act[k]);
      kkt.block(0, n + k, n, 1) = g.row(act[k]).transpose();
      rhs(n + k) = h(act[k]);
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(kkt);
    if (lu.rank() < n + na) continue;  // dependent active rows: try the next guess
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd xp = sol.head(n);
    bool ok = mi == 0 || (g * xp - h).maxCoeff() <= 1e-9;
    for (int k = 0; k < na; ++k) ok = ok && sol(n + k) >= -1e-9 * (1.0 + sol.tail(na).cwiseAbs().maxCoeff());
    if (!ok) continue;
    res.polished = true;
    res.x = xp;
    res.y.setZero();
    for (int k = 0; k < na; ++k) res.y(row_of[act[k]]) += sign_of[act[k]] * row_scale(act[k]) * sol(n + k);
  }
  return res;
}

}  // namespace slb::mpc::testing
