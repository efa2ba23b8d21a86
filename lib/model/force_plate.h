// Force plates as a lab reads them. A plate reports the ground reaction force F (N, on the body, world frame) and its moment M (N m) about the plate's
// origin O, which lies on the plate surface (z = 0 of the world). The centre of pressure on the
// surface is where the horizontal moment vanishes (FACTS §6, plate types 2/4):
//   CoP = O + (-M_y / F_z, M_x / F_z),
// and the CoP of several plates is their F_z-weighted mean. A plate with F_z below `min_fz_n`
// carries no foot: its CoP is undefined (reported, never made up).
#pragma once

#include <array>

#include "model/types.h"

namespace slb::model {

inline constexpr int kMaxPlates = 4;

struct PlateReading {
  Vec3 origin_m{Vec3::Zero()};  // plate origin in the world (on the surface)
  Vec3 force_n{Vec3::Zero()};
  Vec3 moment_nm{Vec3::Zero()};  // about origin_m
};

struct CopResult {
  bool valid{false};
  Vec2 cop_m{Vec2::Zero()};   // combined CoP, world (x, y)
  double fz_n{0.0};           // total vertical force
  Vec3 force_n{Vec3::Zero()}; // total force
};

/// CoP of one plate; false when |F_z| < min_fz_n.
bool PlateCop(const PlateReading& plate, double min_fz_n, Vec2* cop_m);

/// Combined CoP of `n` plates (plates without load are left out; invalid when none is loaded).
CopResult CombinedCop(const PlateReading* plates, int n, double min_fz_n = 20.0);

}  // namespace slb::model
