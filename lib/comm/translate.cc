#include "comm/translate.h"

#include <cmath>

namespace slb::comm {

slb_lcm::mocap_frame_t ToMessage(const model::MarkerFrame& frame, const model::MarkerSet& set) {
  slb_lcm::mocap_frame_t m{};
  m.utime = frame.utime_us;
  m.frame = frame.utime_us / 10000;
  m.num_markers = static_cast<int16_t>(set.size());
  m.names.resize(set.size());
  m.position.resize(set.size());
  m.occluded.resize(set.size());
  for (int i = 0; i < set.size(); ++i) {
    m.names[i] = set.markers[i].name;
    m.position[i].resize(3);
    for (int k = 0; k < 3; ++k) m.position[i][k] = frame.occluded[i] ? std::nan("") : frame.position(k, i);
    m.occluded[i] = frame.occluded[i] != 0;
  }
  return m;
}

bool FromMessage(const slb_lcm::mocap_frame_t& msg, const model::MarkerSet& set, model::MarkerFrame* frame) {
  if (msg.num_markers < 0 || static_cast<int>(msg.names.size()) != msg.num_markers ||
      static_cast<int>(msg.position.size()) != msg.num_markers) {
    return false;
  }
  frame->utime_us = msg.utime;
  for (int i = 0; i < set.size(); ++i) frame->occluded[i] = 1;
  for (int i = 0; i < msg.num_markers; ++i) {
    const int k = set.Index(msg.names[i]);
    if (k < 0) return false;
    const bool occ = msg.occluded[i];
    if (msg.position[i].size() != 3) return false;
    for (int c = 0; c < 3; ++c) {
      frame->position(c, k) = occ ? std::nan("") : msg.position[i][c];
      if (!occ && !std::isfinite(msg.position[i][c])) return false;
    }
    frame->occluded[k] = occ ? 1 : 0;
  }
  return true;
}

slb_lcm::arm_status_t ToMessage(int arm, std::int32_t frame_id, const drivers::ArmState& s, std::int8_t state) {
  slb_lcm::arm_status_t m{};
  m.utime = s.utime_us;
  m.arm = static_cast<int16_t>(arm);
  m.frame_id = frame_id;
  for (int j = 0; j < 7; ++j) {
    m.position[j] = s.q[j];
    m.velocity[j] = s.qd[j];
    m.torque[j] = s.tau[j];
  }
  m.state = state;
  return m;
}

bool FromMessage(const slb_lcm::arm_status_t& msg, int num_arms, drivers::ArmState* s) {
  if (msg.arm < 0 || msg.arm >= num_arms) return false;
  for (int j = 0; j < 7; ++j) {
    if (!std::isfinite(msg.position[j]) || !std::isfinite(msg.velocity[j])) return false;
  }
  s->utime_us = msg.utime;
  for (int j = 0; j < 7; ++j) {
    s->q[j] = msg.position[j];
    s->qd[j] = msg.velocity[j];
    s->tau[j] = msg.torque[j];
  }
  return true;
}

slb_lcm::arm_command_t ToMessage(int arm, const drivers::ArmCommand& c, bool hold) {
  slb_lcm::arm_command_t m{};
  m.utime = c.utime_us;
  m.arm = static_cast<int16_t>(arm);
  for (int j = 0; j < 7; ++j) {
    m.position[j] = c.q[j];
    m.velocity[j] = c.qd[j];
    m.acceleration[j] = c.qdd[j];
  }
  m.hold = hold;
  return m;
}

bool FromMessage(const slb_lcm::arm_command_t& msg, int num_arms, drivers::ArmCommand* c, bool* hold) {
  if (msg.arm < 0 || msg.arm >= num_arms) return false;
  c->utime_us = msg.utime;
  for (int j = 0; j < 7; ++j) {
    c->q[j] = msg.position[j];
    c->qd[j] = msg.velocity[j];
    c->qdd[j] = msg.acceleration[j];
  }
  *hold = msg.hold;
  return true;  // finiteness is the limiter's job: a non-finite command becomes a hold there
}

slb_lcm::force_plate_t ToMessage(std::int64_t utime, int plate, const model::PlateReading& r) {
  slb_lcm::force_plate_t m{};
  m.utime = utime;
  m.plate = static_cast<int16_t>(plate);
  for (int k = 0; k < 3; ++k) {
    m.origin[k] = r.origin_m[k];
    m.force[k] = r.force_n[k];
    m.moment[k] = r.moment_nm[k];
  }
  return m;
}

bool FromMessage(const slb_lcm::force_plate_t& msg, model::PlateReading* r) {
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(msg.force[k]) || !std::isfinite(msg.moment[k])) return false;
    r->origin_m[k] = msg.origin[k];
    r->force_n[k] = msg.force[k];
    r->moment_nm[k] = msg.moment[k];
  }
  return true;
}

slb_lcm::controller_status_t ToMessage(std::int64_t step, const control::ControllerStatus& s, int overruns) {
  slb_lcm::controller_status_t m{};
  m.utime = s.utime_us;
  m.step = step;
  m.mode = static_cast<int8_t>((s.flags & control::kStatusHold) ? 3 : 2);
  m.flags = ((s.flags & control::kStatusMocapStale) ? 1 : 0) | ((s.flags & control::kStatusArmStale) ? 2 : 0) |
            ((s.flags & control::kStatusQpFailed) ? 4 : 0);
  m.kalman_gain_norm = s.k_f;
  m.com[0] = s.com.x();
  m.com[1] = s.com.y();
  m.sup[0] = s.sup.x();
  m.sup[1] = s.sup.y();
  m.hcom[0] = s.hcom.x();
  m.hcom[1] = s.hcom.y();
  m.com_sup_distance = s.com_sup_m;
  m.solve_us = s.qp_us;
  m.iterations = s.iterations;
  m.kkt_residual = s.kkt_residual;
  m.overruns = overruns;
  return m;
}

}  // namespace slb::comm
