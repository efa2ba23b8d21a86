// Configuration of the state estimator (paper section II-B): process and measurement noise per
// group of points, the staleness limit and the scaling used in the published gain norm K_F.
// Loaded from data/estimation.toml (the model these numbers parameterise is in
// lib/estimation/README.md). Every value is SI once loaded.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "estimation/state_layout.h"

namespace slb {
class DataFile;
}

namespace slb::estimation {

/// Noise of one group of points. Each coordinate of each point of the group is a constant-velocity
/// model driven by continuous white acceleration noise of spectral density
/// q = velocity_walk_std_mps^2 / (1 s)  [m^2/s^3] (the velocity random walk then has standard
/// deviation velocity_walk_std_mps after one second), measured with white noise of std
/// measurement_std_m.
struct GroupNoise {
  double velocity_walk_std_mps{0.3};     ///< [m/s] after 1 s; sets q [m^2/s^3]. > 0.
  double measurement_std_m{0.002};       ///< [m] std of one measured coordinate. > 0.
  double initial_velocity_std_mps{0.5};  ///< [m/s] velocity std when a coordinate is initialised. > 0.

  /// Process noise spectral density q [m^2/s^3].
  double SpectralDensity() const { return velocity_walk_std_mps * velocity_walk_std_mps; }

  /// The fields of a group's table of data/estimation.toml, declared once (common/config_fields.h).
  template <class Archive>
  void Visit(Archive* a);
};

/// Group names as used in data/estimation.toml, indexed by NoiseGroup.
inline constexpr std::array<const char*, kNumNoiseGroups> kGroupNames = {"com",      "sup",   "hcom",
                                                                         "shoulder", "elbow", "wrist"};

struct EstimatorConfig {
  /// Noise per group, indexed by NoiseGroup (com, sup, hcom, shoulder, elbow, wrist). The
  /// defaults are the values shipped in data/estimation.toml (a test keeps them equal).
  std::array<GroupNoise, kNumNoiseGroups> groups{{
      {0.3, 0.002, 0.5},   // com
      {0.1, 0.0015, 0.2},  // sup
      {0.3, 0.002, 0.5},   // hcom
      {0.3, 0.001, 0.5},   // shoulder
      {1.0, 0.001, 1.0},   // elbow
      {1.0, 0.001, 1.0},   // wrist
  }};

  /// A coordinate without a valid measurement for longer than this is stale [s] (reported by
  /// StateEstimator::AnyStale; the controller holds the arms). > 0.
  double max_occlusion_s{0.2};
  /// tau [s] in K_F = ||D K||_F, D = diag(1 on position rows, tau on velocity rows). The velocity
  /// rows of K are in 1/s; tau = the mocap frame period makes each coordinate contribute
  /// alpha^2 + beta^2 of the equivalent alpha-beta filter; tau = 1 s gives the raw SI norm. >= 0.
  double gain_velocity_time_constant_s{0.01};
  /// Innovation gate k: a row of a known coordinate with |z - x| > k sqrt(p00 + r) (a marker swap
  /// or a ghost marker) is rejected like an occluded one. 0 disables the gate. >= 0.
  double innovation_gate_sigma{0.0};

  const GroupNoise& group(NoiseGroup g) const { return groups[static_cast<std::size_t>(g)]; }
  GroupNoise& group(NoiseGroup g) { return groups[static_cast<std::size_t>(g)]; }

  /// Throws slb::Error "<source>: <field path>: <what>" when a value is not finite or outside the
  /// bounds of Visit (FieldChecker: the bounds a file is read with).
  void Validate(const std::string& source = "EstimatorConfig") const;

  /// The fields of data/estimation.toml and their layout, declared once (common/config_fields.h).
  template <class Archive>
  void Visit(Archive* a);
};

/// Reads an estimator configuration (format: data/estimation.toml). Errors name file, line, field.
EstimatorConfig LoadEstimatorConfig(const std::filesystem::path& file);
EstimatorConfig EstimatorConfigFromDataFile(const slb::DataFile& file);
/// data/estimation.toml from slb::DataDir().
EstimatorConfig LoadDefaultEstimatorConfig();

}  // namespace slb::estimation
