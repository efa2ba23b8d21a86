// Winter's anthropometric table (data/anthropometrics/winter.toml) and a participant's segments.
// A segment's mass is mass_fraction * body mass; its CoM lies com_fraction of its length from its
// proximal end; lengths are fractions of body height.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace slb::model {

struct SegmentFractions {
  std::string name;
  double mass_fraction{0.0};  // of body mass
  double com_fraction{0.0};   // of segment length, from the proximal end
  int count{1};               // 2 for paired limbs
};

struct AnthropometricTable {
  std::string source;
  std::vector<SegmentFractions> segments;            // disjoint; sum(count * mass) = 1
  std::map<std::string, SegmentFractions> composite;  // total_leg, hat, trunk_head_neck
  std::map<std::string, double> length_fraction;      // of height

  /// Sum over the disjoint segments of count * mass_fraction (1 for a complete table).
  double TotalMassFraction() const;
  const SegmentFractions& Segment(const std::string& name) const;
  const SegmentFractions& Composite(const std::string& name) const;
  double LengthFraction(const std::string& name) const;
};

/// Reads the table; checks fractions lie in (0, 1], the disjoint segments sum to 1 (to 1e-9) and
/// each composite's mass equals the sum of its parts. Errors name the file and field.
AnthropometricTable LoadAnthropometricTable(const std::filesystem::path& file);

/// A participant's body as the model uses it (paper II-B): a trunk pivoting at the hips and two
/// straight legs; head and arms either neglected (paper assumption ii) or lumped with the trunk.
struct HumanSegments {
  double height_m{0.0};
  double mass_kg{0.0};
  double trunk_length_m{0.0};   // greater trochanter -> glenohumeral: (shoulder_h - hip_h) * height
  double leg_length_m{0.0};     // hip joint -> floor: hip_height * height
  double hip_width_m{0.0};
  double trunk_mass_kg{0.0};    // trunk alone (paper) ...
  double trunk_com_fraction{0.0};
  double hat_mass_kg{0.0};      // ... or head + arms + trunk (whole-body physics)
  double hat_com_fraction{0.0};
  double leg_mass_kg{0.0};      // one leg
  double leg_com_fraction{0.0}; // from the hip
};

/// Segments of a participant of `height_m` and `mass_kg`; throws slb::Error for values outside
/// 0.5-2.5 m or 20-300 kg.
HumanSegments ComputeHumanSegments(const AnthropometricTable& table, double height_m, double mass_kg);

}  // namespace slb::model
