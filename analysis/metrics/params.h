// Parameters of one run of the analysis (stored as analyses.params_json, SCHEMA.md). Every field
// has its unit in the name or the comment; the defaults are the paper's (section III): first-order
// Butterworth low-pass, 2 Hz, zero-phase, on 100 Hz motion-capture and force-plate data.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/filter/butterworth.h"
#include "model/model_files.h"

namespace slb::analysis {

struct MetricsParams {
  double cutoff_hz{2.0};                      // Butterworth -3 dB frequency of one pass, Hz
  int order{1};                               // Butterworth order (one pass)
  PadConvention pad{PadConvention::kMatlab};  // filtfilt edge padding
  double min_valid_fraction{0.5};   // a trial with fewer valid frames (of its mocap frames) is excluded
  double min_fz_n{20.0};            // a plate with |Fz| below this carries no foot (no CoP)
  double max_arm_gap_s{0.01};       // arm samples bracketing a mocap time may be at most this far apart
  double max_frame_gap_factor{1.5}; // a gap > factor * median frame period breaks a filter run
  double ellipse_level{0.95};       // coverage of the GRF prediction ellipse
  // Which conditions wear the backpack and arms is not a parameter: it is the study vocabulary
  // (model::WearsBackpack: HOnly no, NoComp and Comp yes). Analyses stored before this rule was
  // one have "conditions_without_backpack": ["HOnly"] in their params_json, which FromJson accepts.
  std::string marker_set{model::kMarkerSetFile};  // relative to slb::DataDir()
  std::string backpack{model::kBackpackFile};     // relative to slb::DataDir()
  std::string anthropometrics{model::kAnthropometricsFile};

  /// Throws slb::Error naming the field for a value out of range (order 1..10, cutoff > 0, ...).
  void Validate() const;
  nlohmann::json ToJson() const;
  /// Reads the fields present in `j` (others keep their defaults); `what` names the source in
  /// error messages ("analysis 3 params_json").
  static MetricsParams FromJson(const nlohmann::json& j, const std::string& what);
};

/// The software version recorded with an analysis.
const char* SoftwareVersion();

}  // namespace slb::analysis
