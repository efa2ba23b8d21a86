#include "model/force_plate.h"

#include <cmath>

namespace slb::model {

bool PlateCop(const PlateReading& plate, double min_fz_n, Vec2* cop_m) {
  const double fz = plate.force_n.z();
  if (!(std::abs(fz) >= min_fz_n)) return false;
  *cop_m = Horizontal(plate.origin_m) + Vec2(-plate.moment_nm.y() / fz, plate.moment_nm.x() / fz);
  return true;
}

CopResult CombinedCop(const PlateReading* plates, int n, double min_fz_n) {
  CopResult r;
  Vec2 weighted = Vec2::Zero();
  for (int i = 0; i < n; ++i) {
    r.force_n += plates[i].force_n;
    Vec2 c;
    if (!PlateCop(plates[i], min_fz_n, &c)) continue;
    weighted += plates[i].force_n.z() * c;
    r.fz_n += plates[i].force_n.z();
  }
  if (r.fz_n != 0.0) {
    r.valid = true;
    r.cop_m = weighted / r.fz_n;
  }
  return r;
}

}  // namespace slb::model
