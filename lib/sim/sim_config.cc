#include "sim/sim_config.h"

#include <array>
#include <string>

#include "common/config_fields.h"
#include "common/data_file.h"

namespace slb::sim {
namespace {

// A trait's table { mean, sd, min, max } in dimension `d`: normal(mean, sd) clamped to [min, max].
template <class Archive>
void VisitTrait(Archive* a, TraitDistribution* t, Dimension d) {
  a->Visit("mean", &t->mean, {.unit = d});
  a->Visit("sd", &t->sd, {.unit = d, .bound = NonNegative()});
  a->Visit("min", &t->min, {.unit = d});
  a->Visit("max", &t->max, {.unit = d});
  a->Check("mean", t->min <= t->mean && t->mean <= t->max, "expected min <= mean <= max");
}

constexpr Field kFraction{.bound = Open(0.0, 1.0)};
constexpr std::array<Word<bool>, 2> kBodyModels{{{"dynamic", false}, {"kinematic", true}}};

// The fields of data/sim/lab.toml and their layout, declared once (common/config_fields.h).
template <class Archive>
void Visit(Archive* a, LabConfig* c) {
  a->Table("population", [&](auto* t) {
    auto& p = c->population;
    t->Visit("height_mean", &p.height_mean_m, {.unit = Dimension::kLength, .bound = Positive()});
    t->Visit("height_sd", &p.height_sd_m, {.unit = Dimension::kLength, .bound = NonNegative()});
    t->Visit("mass_mean", &p.mass_mean_kg, {.unit = Dimension::kMass, .bound = Positive()});
    t->Visit("mass_sd", &p.mass_sd_kg, {.unit = Dimension::kMass, .bound = NonNegative()});
    const auto trait = [&](const char* key, TraitDistribution* v, Dimension d) {
      t->Table(key, [&](auto* u) { VisitTrait(u, v, d); });
    };
    trait("reach_fraction", &p.reach_fraction, Dimension::kDimensionless);
    t->Check("reach_fraction", p.reach_fraction.min > 0 && p.reach_fraction.max <= 1,
             "expected fractions in (0, 1]");
    trait("bend_bandwidth", &p.bend_bandwidth_hz, Dimension::kFrequency);
    t->Check("bend_bandwidth", p.bend_bandwidth_hz.min > 0, "expected min > 0");
    trait("balance_margin", &p.balance_margin, Dimension::kDimensionless);
    t->Check("balance_margin", p.balance_margin.min >= 0 && p.balance_margin.max < 1,
             "expected fractions in [0, 1)");
    trait("max_bend", &p.max_bend_rad, Dimension::kAngle);
    trait("sway", &p.sway_rad, Dimension::kAngle);
    trait("button_depression", &p.button_depression_rad, Dimension::kAngle);
    t->Visit("trial_cv", &p.trial_cv, {.bound = Closed(0.0, 0.5)});
  });
  a->Table("body", [&](auto* t) {
    auto& b = c->body;
    t->Visit("model", &b.kinematic, kBodyModels, {.optional = true});
    t->Visit("initial_bend", &b.initial_bend_rad, {.unit = Dimension::kAngle});
    t->Visit("reach_fraction_of_height", &b.reach_fraction_of_height, kFraction);
    t->Visit("foot_length_fraction", &b.foot_length_fraction, kFraction);
    t->Visit("heel_fraction", &b.heel_fraction, kFraction);
    t->Visit("foot_width_fraction", &b.foot_width_fraction, kFraction);
    t->Visit("tandem_spacing_fraction", &b.tandem_spacing_fraction, kFraction);
    t->Visit("hat_gyration_fraction", &b.hat_gyration_fraction, kFraction);
    t->Visit("button_debounce", &b.button_debounce_s, {.unit = Dimension::kTime, .bound = NonNegative()});
    t->Visit("foot_lift_debounce", &b.foot_lift_debounce_s,
             {.unit = Dimension::kTime, .bound = NonNegative()});
  });
  a->Table("treadmill", [&](auto* t) {
    // m/s^2 (no [units] entry).
    t->Visit("acceleration_limit", &c->treadmill.acceleration_limit_mps2, {.bound = Positive()});
    t->Visit("speed_noise_sd", &c->treadmill.speed_noise_sd_mps,
             {.unit = Dimension::kVelocity, .bound = NonNegative()});
  });
  a->Table("mocap", [&](auto* t) {
    auto& m = c->mocap;
    t->Visit("rate", &m.rate_hz, {.unit = Dimension::kFrequency, .bound = Positive()});
    t->Visit("noise_sd", &m.noise_sd_m, {.unit = Dimension::kLength, .bound = NonNegative()});
    t->Visit("latency", &m.latency_s, {.unit = Dimension::kTime, .bound = NonNegative()});
    t->Visit("occlusion_rate", &m.occlusion_rate_hz, {.unit = Dimension::kFrequency, .bound = NonNegative()});
    t->Visit("occlusion_mean_duration", &m.occlusion_mean_duration_s,
             {.unit = Dimension::kTime, .bound = Positive()});
  });
  a->Table("force_plates", [&](auto* t) {
    auto& f = c->plates;
    t->Visit("rate", &f.rate_hz, {.unit = Dimension::kFrequency, .bound = Positive()});
    t->Visit("force_noise_sd", &f.force_noise_sd_n, {.unit = Dimension::kForce, .bound = NonNegative()});
    t->Visit("moment_noise_sd", &f.moment_noise_sd_nm, {.unit = Dimension::kTorque, .bound = NonNegative()});
    t->Visit("belt_gap", &f.belt_gap_m, {.unit = Dimension::kLength, .bound = NonNegative()});
  });
  a->Table("arms", [&](auto* t) {
    auto& r = c->arms;
    t->Visit("servo_bandwidth", &r.servo_bandwidth_hz, {.unit = Dimension::kFrequency, .bound = Positive()});
    t->Visit("feedback_delay", &r.feedback_delay_s, {.unit = Dimension::kTime, .bound = NonNegative()});
    t->Visit("position_margin", &r.position_margin_rad, {.unit = Dimension::kAngle, .bound = NonNegative()});
  });
}

}  // namespace

LabConfig LoadLabConfig(const std::filesystem::path& file) {
  const DataFile f = DataFile::Load(file);
  LabConfig c;
  ReadFields(f, [&](FieldReader* a) { Visit(a, &c); });
  return c;
}

}  // namespace slb::sim
