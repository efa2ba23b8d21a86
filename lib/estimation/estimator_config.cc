#include "estimation/estimator_config.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"

namespace slb::estimation {

template <class Archive>
void GroupNoise::Visit(Archive* a) {
  a->Visit("velocity_walk_std", &velocity_walk_std_mps, {.unit = Dimension::kVelocity, .bound = Positive()});
  a->Visit("measurement_std", &measurement_std_m, {.unit = Dimension::kLength, .bound = Positive()});
  a->Visit("initial_velocity_std", &initial_velocity_std_mps,
           {.unit = Dimension::kVelocity, .bound = Positive()});
}

template <class Archive>
void EstimatorConfig::Visit(Archive* a) {
  for (int i = 0; i < kNumNoiseGroups; ++i) {
    a->Visit(kGroupNames[static_cast<std::size_t>(i)], &groups[static_cast<std::size_t>(i)]);
  }
  a->Table("timing", [&](auto* t) {
    t->Visit("max_occlusion", &max_occlusion_s, {.unit = Dimension::kTime, .bound = Positive()});
  });
  a->Table("gain_norm", [&](auto* t) {  // 0: position rows only
    t->Visit("velocity_time_constant", &gain_velocity_time_constant_s,
             {.unit = Dimension::kTime, .bound = NonNegative()});
  });
  // [gate] is optional: without it the innovation gate is off (0).
  a->Table("gate",
           [&](auto* t) { t->Visit("innovation_sigma", &innovation_gate_sigma, {.bound = NonNegative()}); },
           {.optional = true});
}

void EstimatorConfig::Validate(const std::string& source) const {
  // The same visits as the file's reader, on a copy (the checker only reads).
  FieldChecker check(source);
  EstimatorConfig copy = *this;
  copy.Visit(&check);
}

EstimatorConfig EstimatorConfigFromDataFile(const DataFile& file) {
  EstimatorConfig c;
  ReadFields(file, [&](FieldReader* a) { c.Visit(a); });
  return c;
}

EstimatorConfig LoadEstimatorConfig(const std::filesystem::path& file) {
  return EstimatorConfigFromDataFile(DataFile::Load(file));
}

EstimatorConfig LoadDefaultEstimatorConfig() { return LoadEstimatorConfig(DataDir() / "estimation.toml"); }

}  // namespace slb::estimation
