#include "planning/planner_config.h"

#include <algorithm>
#include <cmath>
#include <string_view>
#include <vector>

#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"

namespace slb::planning {

template <class Archive>
void PlannerConfig::Visit(Archive* a) {
  a->Table("cost", [&](auto* t) {
    t->Visit("gamma", &gamma, {.bound = Positive()});
    t->Visit("zeta", &zeta, {.bound = Positive()});
  });
  a->Table("descent", [&](auto* t) {
    t->Visit("step_scale", &step_scale, {.bound = OpenClosed(0.0, 1.0)});
    t->Visit("momentum", &momentum);
    t->Visit("max_iterations", &max_iterations, {.bound = Closed(1, 1000000)});
    t->Visit("gradient_tolerance", &gradient_tolerance, {.bound = Positive()});
    t->Visit("warm_start", &warm_start);
  });
  a->Table("reference", [&](auto* t) {
    t->Visit("damping", &damping, {.bound = NonNegative()});
    t->Visit("joint_weights", &joint_weights, {.bound = Positive()});
    t->Visit("k_null", &k_null_per_s, {.unit = Dimension::kFrequency, .bound = NonNegative()});
  });
}

void PlannerConfig::Validate(const std::string& source) const {
  // The same visits as the file's reader, on a copy (the checker only reads).
  FieldChecker check(source);
  PlannerConfig copy = *this;
  copy.Visit(&check);
}

PlannerConfig PlannerConfigFromDataFile(const DataFile& file) {
  PlannerConfig c;
  ReadFields(file, [&](FieldReader* a) { c.Visit(a); });
  return c;
}

PlannerConfig LoadPlannerConfig(const std::filesystem::path& file) {
  return PlannerConfigFromDataFile(DataFile::Load(file));
}

PlannerConfig LoadDefaultPlannerConfig() { return LoadPlannerConfig(DataDir() / "planning.toml"); }

}  // namespace slb::planning
