// The markers a lab places (data/markersets/*.toml) and one motion-capture frame of them.
// A frame holds world positions (m) in the marker set's order and an explicit occlusion flag per
// marker: an occluded marker is never replaced by an older value.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "model/types.h"

namespace slb::model {

enum class MarkerRole { kHipLeft, kHipRight, kBackpack, kHeelLeft, kToeLeft, kHeelRight, kToeRight, kFinger, kOther };

struct MarkerSpec {
  std::string name;
  MarkerRole role{MarkerRole::kOther};
  Vec3 in_backpack{Vec3::Zero()};  // backpack markers only: position in the backpack frame B
};

struct MarkerSet {
  std::string name;
  std::vector<MarkerSpec> markers;
  int hip_left{-1}, hip_right{-1};
  std::vector<int> backpack;  // indices of the backpack cluster
  int heel_left{-1}, toe_left{-1}, heel_right{-1}, toe_right{-1}, finger{-1};

  /// Index of the marker called `name`, or -1.
  int Index(const std::string& name) const;
  int size() const { return static_cast<int>(markers.size()); }
};

/// Reads a marker set; needs both hips and >= 3 backpack markers (non-collinear). At most 64 markers.
MarkerSet LoadMarkerSet(const std::filesystem::path& file);

inline constexpr int kMaxMarkers = 64;

struct MarkerFrame {
  std::int64_t utime_us{0};
  Eigen::Matrix<double, 3, Eigen::Dynamic> position;  // column i = marker i, world frame, m
  std::vector<std::uint8_t> occluded;                 // 1 = occluded (position meaningless)

  explicit MarkerFrame(int n = 0) : position(3, n), occluded(n, 0) { position.setZero(); }
  int size() const { return static_cast<int>(occluded.size()); }
  /// A marker is usable when it is not occluded and its position is finite.
  bool Visible(int i) const { return i >= 0 && !occluded[i] && position.col(i).allFinite(); }
};

}  // namespace slb::model
