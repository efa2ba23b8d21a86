// The model's data files: where each lives under the data folder (slb::DataDir(), or a folder given
// with --data-dir), named once here, and the one loader of the three every participant model
// needs (Winter's table, the backpack as worn, the marker set). The analysis's parameters,
// the C3D maps and the benches store these names relative to the data folder.
#pragma once

#include <filesystem>
#include <string_view>

#include "model/anthropometrics.h"
#include "model/backpack.h"
#include "model/marker_set.h"

namespace slb::model {

inline constexpr std::string_view kAnthropometricsFile = "anthropometrics/winter.toml";
inline constexpr std::string_view kBackpackFile = "backpack.toml";             // two arms, as in the paper
inline constexpr std::string_view kBackpack4ArmsFile = "backpack_4arms.toml";  // four mounts
inline constexpr std::string_view kMarkerSetFile = "markersets/muve.toml";

/// The model's tables as a trial uses them.
struct ModelFiles {
  AnthropometricTable anthropometrics;
  BackpackModel backpack;  // as worn in NoComp and Comp
  MarkerSet markers;

  /// Reads the three files above under `data_dir`; errors name the file and the field.
  static ModelFiles Load(const std::filesystem::path& data_dir);
};

}  // namespace slb::model
