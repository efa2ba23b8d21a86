#include "planning/com_planner.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace slb::planning {
namespace {

constexpr double kPi = 3.14159265358979323846;

// max |g(i, j)| over the first n columns (a plain loop: GCC 12 reports a false
// -Wmaybe-uninitialized in Eigen's AVX-512 reduction of a block with a runtime width).
double MaxAbs(const ChangeMatrix& g, int n) {
  double m = 0.0;
  for (int j = 0; j < n; ++j) m = std::max({m, std::abs(g(0, j)), std::abs(g(1, j))});
  return m;
}

void CheckInput(const ComPlanInput& in) {
  SLB_DEMAND(in.num_stages >= 0 && in.num_stages <= kMaxHorizon,
             "ComPlanInput: num_stages out of 0..kMaxHorizon");
  SLB_DEMAND(in.num_stages == 0 || (in.stage_dt_s > 0.0 && std::isfinite(in.stage_dt_s)),
             "ComPlanInput: stage_dt_s must be > 0");
}

// Velocity of stage k (1..N) for changes d.
Eigen::Vector2d StageVelocity(const ComPlanInput& in, const ChangeMatrix& d, int k) {
  const Eigen::Vector2d prev = k == 1 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(d.col(k - 2));
  return in.pd.col(k) + (d.col(k - 1) - prev) / in.stage_dt_s;
}

}  // namespace

void ComPlanInput::FromHorizon(const estimation::Horizon& h) {
  num_stages = h.num_stages;
  stage_dt_s = h.stage_dt_s;
  for (int k = 0; k <= h.num_stages; ++k) {
    p.col(k) = estimation::Com(h.stage(k));
    pd.col(k) = estimation::ComVelocity(h.stage(k));
    p_sup.col(k) = estimation::Sup(h.stage(k));
  }
}

double PlanCost(const PlannerConfig& config, const ComPlanInput& in, const ChangeMatrix& d) {
  CheckInput(in);
  double j = 0.0;
  for (int k = 1; k <= in.num_stages; ++k) {
    const Eigen::Vector2d e = in.p.col(k) + d.col(k - 1) - in.p_sup.col(k);
    j += config.gamma * e.squaredNorm() + config.zeta * StageVelocity(in, d, k).squaredNorm();
  }
  return j;
}

void PlanGradient(const PlannerConfig& config, const ComPlanInput& in, const ChangeMatrix& d,
                  ChangeMatrix* g) {
  CheckInput(in);
  const int n = in.num_stages;
  const double c = 2.0 * config.zeta / in.stage_dt_s;
  Eigen::Vector2d v_next = Eigen::Vector2d::Zero();  // pd_{k+1}, 0 beyond the horizon
  for (int k = n; k >= 1; --k) {
    const Eigen::Vector2d v = StageVelocity(in, d, k);
    const Eigen::Vector2d e = in.p.col(k) + d.col(k - 1) - in.p_sup.col(k);
    g->col(k - 1) = 2.0 * config.gamma * e + c * (v - v_next);
    v_next = v;
  }
}

void HessianEigenvalueRange(const PlannerConfig& config, int n, double h, double* lambda_min,
                            double* lambda_max) {
  SLB_DEMAND(n >= 1 && h > 0.0, "HessianEigenvalueRange: needs n >= 1 and h > 0");
  const double scale = 2.0 * config.zeta / (h * h);
  const double s_min = std::sin(kPi / (2.0 * (2.0 * n + 1.0)));
  const double s_max = std::sin((2.0 * n - 1.0) * kPi / (2.0 * (2.0 * n + 1.0)));
  *lambda_min = 2.0 * config.gamma + scale * 4.0 * s_min * s_min;
  *lambda_max = 2.0 * config.gamma + scale * 4.0 * s_max * s_max;
}

void ComPlanner::Setup(const PlannerConfig& config) {
  config.Validate();
  config_ = config;
  setup_ = true;
  n_ = 0;
  h_ = 0.0;
  d_.setZero();
  d_rate_.setZero();
}

ComPlanResult ComPlanner::Plan(const ComPlanInput& in) {
  SLB_DEMAND(setup_, "ComPlanner::Plan before Setup");
  CheckInput(in);
  ComPlanResult out;
  const int n = in.num_stages;
  // Warm start only when the previous plan had the same stages; otherwise start from zero.
  if (!config_.warm_start || n != n_ || in.stage_dt_s != h_) d_.setZero();
  n_ = n;
  h_ = in.stage_dt_s;
  if (n == 0) {
    out.converged = true;
    return out;
  }
  ChangeMatrix zero = ChangeMatrix::Zero();
  out.cost_initial = PlanCost(config_, in, zero);
  double l_min = 0.0, l_max = 0.0;
  HessianEigenvalueRange(config_, n, in.stage_dt_s, &l_min, &l_max);
  if (config_.momentum) {
    const double sq_min = std::sqrt(l_min), sq_max = std::sqrt(l_max);
    const double rate = (sq_max - sq_min) / (sq_max + sq_min);
    out.step = config_.step_scale * 4.0 / ((sq_max + sq_min) * (sq_max + sq_min));
    out.momentum = rate * rate;
  } else {
    out.step = config_.step_scale * 2.0 / (l_min + l_max);
  }
  for (int j = 0; j < n; ++j) d_prev_.col(j) = d_.col(j);  // no momentum at the start
  for (;;) {
    PlanGradient(config_, in, d_, &g_);
    out.gradient_inf = MaxAbs(g_, n);
    if (out.gradient_inf <= config_.gradient_tolerance) {
      out.converged = true;
      break;
    }
    if (out.iterations >= config_.max_iterations) break;
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d current = d_.col(j);
      d_.col(j) += -out.step * g_.col(j) + out.momentum * (current - d_prev_.col(j));
      d_prev_.col(j) = current;
    }
    ++out.iterations;
  }
  out.cost = PlanCost(config_, in, d_);
  for (int k = 1; k <= n; ++k) {
    const Eigen::Vector2d prev = k == 1 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(d_.col(k - 2));
    d_rate_.col(k - 1) = (d_.col(k - 1) - prev) / in.stage_dt_s;
  }
  return out;
}

}  // namespace slb::planning
