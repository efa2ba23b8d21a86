#include "mpc/qp_kkt.h"

#include <algorithm>
#include <cmath>

namespace slb::mpc {

const char* QpStatusName(QpStatus s) {
  switch (s) {
    case QpStatus::kSolved: return "solved";
    case QpStatus::kMaxIterations: return "max_iter";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kNumerical: return "numerical";
  }
  return "unknown";
}

KktReport CheckKkt(const QpStructure& s, const ArmQp& qp, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& y, const SolverSettings& settings, KktWorkspace* ws) {
  KktReport k;
  s.MultiplyA(x, ws->ax);
  s.MultiplyAt(y, ws->aty);
  if (qp.p.size() > 0) {
    ws->px.noalias() = qp.p * x;
  } else {
    s.MultiplyP(qp.mp, qp.mv, qp.mr, qp.mw, x, ws->work, ws->px);
  }
  double primal = 0.0, comp = 0.0;
  for (int r = 0; r < s.num_constraints(); ++r) {
    const double ax = ws->ax(r);
    const double lo = qp.lo(r), hi = qp.hi(r);
    primal = std::max(primal, std::max(lo - ax, ax - hi));
    const double yr = y(r);
    if (yr > 0.0) {
      const double slack = hi >= kInfinity ? kInfinity : std::max(hi - ax, 0.0);
      comp = std::max(comp, yr * slack);
    } else if (yr < 0.0) {
      const double slack = lo <= -kInfinity ? kInfinity : std::max(ax - lo, 0.0);
      comp = std::max(comp, -yr * slack);
    }
  }
  k.primal_residual = std::max(primal, 0.0);
  k.complementarity = comp;
  k.dual_residual = (ws->px + qp.g + ws->aty).lpNorm<Eigen::Infinity>();
  k.dual_scale = std::max({ws->px.lpNorm<Eigen::Infinity>(), qp.g.lpNorm<Eigen::Infinity>(),
                           ws->aty.lpNorm<Eigen::Infinity>()});
  k.multiplier_scale = std::max(1.0, y.lpNorm<Eigen::Infinity>());
  k.passed = std::isfinite(k.dual_residual) && std::isfinite(k.primal_residual) &&
             k.primal_residual <= settings.primal_tolerance_abs &&
             k.dual_residual <= settings.dual_tolerance_abs + settings.dual_tolerance_rel * k.dual_scale &&
             k.complementarity <= settings.primal_tolerance_abs * k.multiplier_scale;
  return k;
}

}  // namespace slb::mpc
