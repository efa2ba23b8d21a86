#include "mpc/mpc_config.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"

namespace slb::mpc {

template <class Archive>
void SolverSettings::Visit(Archive* a) {
  a->Visit("primal_tolerance_abs", &primal_tolerance_abs, {.bound = Positive()});
  a->Visit("dual_tolerance_rel", &dual_tolerance_rel, {.bound = Positive()});
  a->Visit("dual_tolerance_abs", &dual_tolerance_abs, {.bound = Positive()});
  a->Visit("max_iterations", &max_iterations, {.bound = Closed(1, 100000)});
}

template <class Archive>
void MpcConfig::Visit(Archive* a) {
  a->Table("horizon", [&](auto* t) {
    t->Visit("stages", &horizon, {.bound = Closed(1, kMaxHorizon)});
    t->Visit("stage_dt", &stage_dt_s, {.unit = Dimension::kTime, .bound = Positive()});
  });
  a->Table("weights", [&](auto* t) {
    // Q_r0 in y order [pe, ve, pw, vw], three axes each.
    const char* blocks[4] = {"elbow_position", "elbow_velocity", "wrist_position", "wrist_velocity"};
    for (int b = 0; b < 4; ++b)
      t->Visit(blocks[b], std::span<double>(q0_diag.data() + 3 * b, 3), {.bound = NonNegative()});
    t->Visit("acceleration", &r0_diag, {.bound = Positive()});
    t->Visit("jerk", &w_diag, {.bound = NonNegative()});
  });
  a->Table("adaptation", [&](auto* t) {
    t->Visit("k0", &k0, {.bound = Positive()});
    t->Visit("floor", &tracking_floor, {.bound = OpenClosed(0.0, 1.0)});
  });
  a->Table("limits", [&](auto* t) {
    t->Visit("position_min", &q_min_rad, {.unit = Dimension::kAngle});
    t->Visit("position_max", &q_max_rad, {.unit = Dimension::kAngle});
    for (int j = 0; j < kJoints; ++j) {
      t->Check("position_max", q_min_rad(j) < q_max_rad(j),
               "expected position_max > position_min for every joint (J" + std::to_string(j + 1) + ")");
    }
    t->Visit("velocity_max", &qd_max_rad_s, {.unit = Dimension::kAngularVelocity, .bound = Positive()});
    t->Visit("acceleration_max", &u_max_rad_s2,
             {.unit = Dimension::kAngularAcceleration, .bound = Positive()});
  });
  a->Visit("solver", &solver);
}

MpcConfig MpcConfigFromTable(const TableView& root) {
  MpcConfig c;
  FieldReader reader(root, /*root=*/true);
  c.Visit(&reader);
  reader.Finish();
  return c;
}

MpcConfig LoadMpcConfig(const std::filesystem::path& file) {
  const DataFile f = DataFile::Load(file);
  return MpcConfigFromTable(f.root());
}

MpcConfig ParseMpcConfig(std::string_view toml_text, std::string_view name) {
  const DataFile f = DataFile::FromString(toml_text, std::string(name));
  return MpcConfigFromTable(f.root());
}

void MpcConfig::Validate(const std::string& source) const {
  // The same visits as the file's reader, on a copy (the checker only reads).
  FieldChecker check(source);
  MpcConfig copy = *this;
  copy.Visit(&check);
}

double TrackingFactor(const MpcConfig& config, double k_f) {
  return std::max(1.0 - k_f / config.k0, config.tracking_floor);
}

double EffortFactor(const MpcConfig& config, double k_f) { return 1.0 + k_f / config.k0; }

}  // namespace slb::mpc
