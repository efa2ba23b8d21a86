#include "estimation/state_estimator.h"

#include <cmath>
#include <limits>
#include <string>

#include "common/error.h"

namespace slb::estimation {

void StateEstimator::Setup(const EstimatorConfig& config, int num_arms) {
  if (num_arms < 0 || num_arms > kMaxArms) {
    throw Error("StateEstimator::Setup: num_arms: expected 0.." + std::to_string(kMaxArms) + ", got " +
                std::to_string(num_arms));
  }
  config.Validate();
  config_ = config;
  num_arms_ = num_arms;
  m_ = MeasurementDim(num_arms);
  for (int c = 0; c < m_; ++c) {
    const GroupNoise& g = config.group(GroupOfPoint(PointOfCoordinate(c)));
    const auto i = static_cast<std::size_t>(c);
    q_[i] = g.SpectralDensity();
    r_[i] = g.measurement_std_m * g.measurement_std_m;
    p0_vel_[i] = g.initial_velocity_std_mps * g.initial_velocity_std_mps;
  }
  Reset();
}

void StateEstimator::Reset() {
  SLB_DEMAND(num_arms_ >= 0, "StateEstimator used before Setup");
  c_.fill(Coordinate{});
  known_.fill(false);
  used_.fill(false);
  age_s_.fill(0.0);
  gain_pos_.fill(1.0);
  gain_vel_.fill(0.0);
  k_f_ = std::sqrt(static_cast<double>(m_));
  last_gain_norm_ = 0.0;
}

void StateEstimator::Predict(double dt) {
  SLB_DEMAND(num_arms_ >= 0, "StateEstimator used before Setup");
  SLB_DEMAND(dt >= 0.0 && std::isfinite(dt), "StateEstimator::Predict: dt must be finite and >= 0");
  const double dt2 = dt * dt;
  const double dt3_3 = dt2 * dt / 3.0;
  const double dt2_2 = dt2 / 2.0;
  for (int i = 0; i < m_; ++i) {
    const auto u = static_cast<std::size_t>(i);
    age_s_[u] += dt;
    if (!known_[u]) continue;
    Coordinate& s = c_[u];
    const double q = q_[u];
    s.x += dt * s.v;
    const double p00 = s.p00 + 2.0 * dt * s.p01 + dt2 * s.p11 + q * dt3_3;
    const double p01 = s.p01 + dt * s.p11 + q * dt2_2;
    s.p11 += q * dt;
    s.p00 = p00;
    s.p01 = p01;
  }
}

// Per coordinate (R and P block diagonal, so this equals the joint update):
//   s = p00 + r, k = [p00; p01] / s, x += k (z - x), P <- (I - k h) P.
UpdateResult StateEstimator::Update(const MeasurementVector& z, const ValidMask& valid) {
  SLB_DEMAND(num_arms_ >= 0, "StateEstimator used before Setup");
  SLB_DEMAND(z.size() == m_ && valid.size() == m_, "StateEstimator::Update: z / mask size != MeasurementDim");
  UpdateResult out;
  const double tau = config_.gain_velocity_time_constant_s;
  const double gate_sigma = config_.innovation_gate_sigma;
  double k_f2 = 0.0;
  double used2 = 0.0;
  for (int i = 0; i < m_; ++i) {
    const auto u = static_cast<std::size_t>(i);
    Coordinate& s = c_[u];
    // Nominal gain from the prior (unknown: the infinite-prior limit (1, 0)).
    double k0 = 1.0, k1 = 0.0;
    if (known_[u]) {
      const double inv_s = 1.0 / (s.p00 + r_[u]);
      k0 = s.p00 * inv_s;
      k1 = s.p01 * inv_s;
    }
    gain_pos_[u] = k0;
    gain_vel_[u] = k1;
    k_f2 += k0 * k0 + (tau * k1) * (tau * k1);
    used_[u] = false;
    if (!valid(i)) continue;
    const double zi = z(i);
    if (!std::isfinite(zi)) {
      ++out.rows_non_finite;
      continue;
    }
    if (known_[u] && gate_sigma > 0.0 && std::abs(zi - s.x) > gate_sigma * std::sqrt(s.p00 + r_[u])) {
      ++out.rows_gated;
      continue;
    }
    used_[u] = true;
    ++out.rows_used;
    used2 += k0 * k0 + k1 * k1;
    age_s_[u] = 0.0;
    if (!known_[u]) {
      known_[u] = true;
      ++out.rows_initialised;
      s.x = zi;
      s.v = 0.0;
      s.p00 = r_[u];
      s.p01 = 0.0;
      s.p11 = p0_vel_[u];
      continue;
    }
    const double innovation = zi - s.x;
    const double shrink = 1.0 - k0;  // = r / (p00 + r)
    s.x += k0 * innovation;
    s.v += k1 * innovation;
    s.p11 -= k1 * s.p01;
    s.p01 *= shrink;
    s.p00 *= shrink;
  }
  k_f_ = std::sqrt(k_f2);
  last_gain_norm_ = std::sqrt(used2);
  out.k_f = k_f_;
  return out;
}

double StateEstimator::NominalGainNorm() const {
  const double tau = config_.gain_velocity_time_constant_s;
  double sum = 0.0;
  for (int i = 0; i < m_; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (!known_[u]) {
      sum += 1.0;
      continue;
    }
    const double inv_s = 1.0 / (c_[u].p00 + r_[u]);
    const double k0 = c_[u].p00 * inv_s;
    const double k1 = tau * c_[u].p01 * inv_s;
    sum += k0 * k0 + k1 * k1;
  }
  return std::sqrt(sum);
}

bool StateEstimator::AllKnown() const {
  for (int i = 0; i < m_; ++i) {
    if (!known_[static_cast<std::size_t>(i)]) return false;
  }
  return true;
}

double StateEstimator::age_s(int coordinate) const {
  const auto u = static_cast<std::size_t>(coordinate);
  return known_[u] ? age_s_[u] : std::numeric_limits<double>::infinity();
}

bool StateEstimator::AnyStale() const {
  for (int i = 0; i < m_; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (!known_[u] || age_s_[u] > config_.max_occlusion_s) return true;
  }
  return false;
}

void StateEstimator::PredictHorizon(int n, double stage_dt_s, Horizon* out) const {
  SLB_DEMAND(out != nullptr && n >= 0 && n <= kMaxHorizon, "PredictHorizon: n must be in 0..kMaxHorizon");
  SLB_DEMAND(stage_dt_s > 0.0 && std::isfinite(stage_dt_s), "PredictHorizon: stage_dt_s must be > 0");
  if (out->x.rows() < state_dim() || out->x.cols() < n + 1) out->Reserve(num_arms_, n);
  out->num_stages = n;
  out->num_arms = num_arms_;
  out->stage_dt_s = stage_dt_s;
  for (int i = 0; i < m_; ++i) {
    const Coordinate& s = c_[static_cast<std::size_t>(i)];
    const int ip = PositionIndex(i);
    const int iv = VelocityIndex(i);
    for (int k = 0; k <= n; ++k) {
      out->x(ip, k) = s.x + static_cast<double>(k) * stage_dt_s * s.v;
      out->x(iv, k) = s.v;
    }
  }
}

void StateEstimator::GetStateVector(StateVector* x) const {
  x->resize(state_dim());
  for (int i = 0; i < m_; ++i) {
    const Coordinate& s = c_[static_cast<std::size_t>(i)];
    (*x)(PositionIndex(i)) = s.x;
    (*x)(VelocityIndex(i)) = s.v;
  }
}

void StateEstimator::GetCovariance(Eigen::MatrixXd* p) const {
  p->setZero(state_dim(), state_dim());
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m_; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const Coordinate& s = c_[u];
    const int ip = PositionIndex(i);
    const int iv = VelocityIndex(i);
    (*p)(ip, ip) = known_[u] ? s.p00 : inf;
    (*p)(iv, iv) = known_[u] ? s.p11 : inf;
    (*p)(ip, iv) = (*p)(iv, ip) = known_[u] ? s.p01 : 0.0;
  }
}

void StateEstimator::GetLastGain(Eigen::MatrixXd* k) const {
  int cols = 0;
  for (int i = 0; i < m_; ++i) cols += used_[static_cast<std::size_t>(i)] ? 1 : 0;
  k->setZero(state_dim(), cols);
  int col = 0;
  for (int i = 0; i < m_; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (!used_[u]) continue;
    (*k)(PositionIndex(i), col) = gain_pos_[u];
    (*k)(VelocityIndex(i), col) = gain_vel_[u];
    ++col;
  }
}

void StateEstimator::GetLastNominalGain(Eigen::MatrixXd* k) const {
  k->setZero(state_dim(), m_);
  for (int i = 0; i < m_; ++i) {
    const auto u = static_cast<std::size_t>(i);
    (*k)(PositionIndex(i), i) = gain_pos_[u];
    (*k)(VelocityIndex(i), i) = gain_vel_[u];
  }
}

}  // namespace slb::estimation
