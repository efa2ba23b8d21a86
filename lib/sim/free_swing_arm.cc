#include "sim/free_swing_arm.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace slb::sim {

using model::FullJoints;
using model::kArmJoints;
using model::Vec3;

FreeSwingArm::FreeSwingArm(const model::ArmModel& model, const ArmInertias& inertias,
                           const FreeSwingConfig& config, double dt_s)
    : dynamics_(model, inertias), config_(config), dt_s_(dt_s) {
  Reset(FullJoints::Zero());
}

void FreeSwingArm::Reset(const FullJoints& q, const FullJoints& qd) {
  q_ = q;
  qd_ = qd;
  for (int j = 0; j < kArmJoints; ++j) {
    if (!config_.free[j]) qd_[j] = 0.0;
    const model::JointLimits& l = dynamics_.model().limits[j];
    if (config_.joint_limits && !l.continuous()) q_[j] = std::clamp(q_[j], l.lower_rad, l.upper_rad);
  }
  time_s_ = 0.0;
  damping_loss_j_ = 0.0;
  impact_loss_j_ = 0.0;
  limit_hits_ = 0;
  feedback_ = ArmFeedback{q_, qd_, FullJoints::Zero()};
}

Vec3 FreeSwingArm::Gravity(const model::Pose& backpack_world) const {
  return GravityInBase(backpack_world * dynamics_.model().mount);
}

double FreeSwingArm::Energy(const model::Pose& backpack_world) const {
  return dynamics_.KineticEnergy(q_, qd_) + dynamics_.PotentialEnergy(q_, Gravity(backpack_world));
}

FullJoints FreeSwingArm::Acceleration(const FullJoints& q, const FullJoints& qd, const Vec3& gravity,
                                      const JointMask& free) const {
  FullJoints tau;
  for (int j = 0; j < kArmJoints; ++j) tau[j] = -config_.damping_nms[j] * qd[j];
  return dynamics_.ForwardDynamics(q, qd, tau, gravity, free);
}

JointMask FreeSwingArm::MovingJoints(const Vec3& gravity) const {
  JointMask moving = config_.free;
  if (!config_.joint_limits) return moving;
  // A free joint resting on a limit (put there by a stop: q on the limit, qd = 0) is held by it
  // for the step as long as the limit's reaction torque pushes away from the limit; the others are
  // released and the reactions recomputed.
  std::array<int, kArmJoints> side{};  // +1 upper, -1 lower, 0 not resting
  bool any = false;
  for (int j = 0; j < kArmJoints; ++j) {
    const model::JointLimits& l = dynamics_.model().limits[j];
    if (!moving[j] || l.continuous() || qd_[j] != 0.0) continue;
    side[j] = q_[j] == l.upper_rad ? 1 : (q_[j] == l.lower_rad ? -1 : 0);
    if (side[j] != 0) {
      moving[j] = false;
      any = true;
    }
  }
  for (int iter = 0; any && iter < kArmJoints; ++iter) {
    const FullJoints qdd = Acceleration(q_, qd_, gravity, moving);
    FullJoints v = qd_;
    for (int j = 0; j < kArmJoints; ++j) {
      if (!moving[j]) v[j] = 0.0;
    }
    const FullJoints tau = dynamics_.InverseDynamics(q_, v, qdd, gravity);  // what holds each joint
    bool released = false;
    for (int j = 0; j < kArmJoints; ++j) {
      if (side[j] == 0 || moving[j]) continue;
      if (side[j] * tau[j] > 0.0) {  // the limit would have to pull: the joint leaves it
        moving[j] = true;
        released = true;
      }
    }
    if (!released) break;
  }
  return moving;
}

double FreeSwingArm::DampingPower(const FullJoints& qd) const {
  double p = 0.0;
  for (int j = 0; j < kArmJoints; ++j) {
    if (config_.free[j]) p += config_.damping_nms[j] * qd[j] * qd[j];
  }
  return p;
}

void FreeSwingArm::Rk4(double h, const JointMask& moving, const Vec3& g) {
  // Classical RK4 on (q, qd, dissipated energy); joints not moving have qd = qdd = 0 throughout.
  const FullJoints k1q = qd_;
  const FullJoints k1v = Acceleration(q_, qd_, g, moving);
  const FullJoints k2q = qd_ + 0.5 * h * k1v;
  const FullJoints k2v = Acceleration(q_ + 0.5 * h * k1q, k2q, g, moving);
  const FullJoints k3q = qd_ + 0.5 * h * k2v;
  const FullJoints k3v = Acceleration(q_ + 0.5 * h * k2q, k3q, g, moving);
  const FullJoints k4q = qd_ + h * k3v;
  const FullJoints k4v = Acceleration(q_ + h * k3q, k4q, g, moving);
  damping_loss_j_ += h / 6.0 * (DampingPower(k1q) + 2.0 * DampingPower(k2q) + 2.0 * DampingPower(k3q) + DampingPower(k4q));
  q_ += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  qd_ += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

void FreeSwingArm::Stop(int j, const JointMask& moving) {
  // Inelastic stop of joint j: qd += lambda M_ff^-1 e_j with (qd + ...)_j = 0, over the joints
  // that move (the locked ones and those resting on a limit take no part).
  ArmMatrix m;
  dynamics_.MassMatrix(q_, &m);
  for (int i = 0; i < kArmJoints; ++i) {
    if (moving[i]) continue;
    m.row(i).setZero();
    m.col(i).setZero();
    m(i, i) = 1.0;
  }
  const FullJoints x = m.llt().solve(FullJoints::Unit(j));
  const double lambda = -qd_[j] / x[j];
  impact_loss_j_ += 0.5 * lambda * lambda * x[j];  // kinetic energy removed (x_j = e_j' M^-1 e_j)
  qd_ += lambda * x;
  for (int i = 0; i < kArmJoints; ++i) {
    if (!moving[i]) qd_[i] = 0.0;
  }
  qd_[j] = 0.0;
  ++limit_hits_;
}

void FreeSwingArm::Step(const model::Pose& backpack_world) {
  const Vec3 g = Gravity(backpack_world);
  double remaining = dt_s_;
  // A step that crosses a limit is cut at the crossing (regula falsi on the first joint to cross),
  // the joint stopped there, and the rest of the step integrated on.
  for (int event = 0; event <= kArmJoints && remaining > 0.0; ++event) {
    const JointMask moving = MovingJoints(g);
    const FullJoints q0 = q_, qd0 = qd_;
    const double loss0 = damping_loss_j_;
    Rk4(remaining, moving, g);
    if (!config_.joint_limits) {
      remaining = 0.0;
      break;
    }
    int hit = -1;
    double frac = 1.0, limit = 0.0;
    for (int j = 0; j < kArmJoints; ++j) {
      const model::JointLimits& l = dynamics_.model().limits[j];
      if (!moving[j] || l.continuous()) continue;
      if (q_[j] > l.lower_rad && q_[j] < l.upper_rad) continue;
      const double lim = q_[j] <= l.lower_rad ? l.lower_rad : l.upper_rad;
      const double f = q_[j] == q0[j] ? 0.0 : (lim - q0[j]) / (q_[j] - q0[j]);
      if (f < frac || hit < 0) {
        frac = std::clamp(f, 0.0, 1.0);
        hit = j;
        limit = lim;
      }
    }
    if (hit < 0) {
      remaining = 0.0;
      break;
    }
    double a = 0.0, b = 1.0, qa = q0[hit], qb = q_[hit], at = 1.0;  // the state at b is past the limit
    for (int it = 0; it < 4; ++it) {
      q_ = q0;
      qd_ = qd0;
      damping_loss_j_ = loss0;
      Rk4(frac * remaining, moving, g);
      at = frac;
      const double qs = q_[hit];
      if (std::abs(qs - limit) < 1e-12 || qb == qa) break;
      if ((qs - limit) * (qb - limit) > 0.0) {
        b = frac;
        qb = qs;
      } else {
        a = frac;
        qa = qs;
      }
      frac = a + (b - a) * (limit - qa) / (qb - qa);
    }
    // The state is at fraction `at` of the remaining step, next to the limit: put the joint on it
    // and stop it.
    q_[hit] = limit;
    Stop(hit, moving);
    remaining -= at * remaining;
  }
  if (config_.joint_limits && remaining > 0.0) {
    // More events in one step than joints (not seen in practice): finish the step and stop every
    // joint past a limit where it is.
    const JointMask moving = MovingJoints(g);
    Rk4(remaining, moving, g);
    for (int j = 0; j < kArmJoints; ++j) {
      const model::JointLimits& l = dynamics_.model().limits[j];
      if (!moving[j] || l.continuous() || (q_[j] > l.lower_rad && q_[j] < l.upper_rad)) continue;
      q_[j] = std::clamp(q_[j], l.lower_rad, l.upper_rad);
      Stop(j, moving);
    }
  }
  time_s_ += dt_s_;

  // Joint torques: what the brakes carry on locked joints, the damping torque on free ones
  // (a joint resting on a limit is held by the limit, not by its motor).
  const FullJoints qdd = Acceleration(q_, qd_, g, MovingJoints(g));
  const FullJoints tau = dynamics_.InverseDynamics(q_, qd_, qdd, g);
  feedback_.q = q_;
  feedback_.qd = qd_;
  for (int j = 0; j < kArmJoints; ++j) {
    feedback_.tau[j] = config_.free[j] ? -config_.damping_nms[j] * qd_[j] : tau[j];
  }
}

}  // namespace slb::sim
