// `slb import c3d`: C3D recordings of another lab (analysis/io/c3d) into the study database, one
// trial per file, so `slb report`, `reanalyze`, `sway` and `export` work on them as on trials this
// toolkit recorded.
//
// What a trial stores (SCHEMA.md):
//  - mocap_samples: every point of the file at its own rate, under its label (padding removed;
//    a repeated label gets "#2", "#3", ... with a warning), NULL and occluded = 1 where the file
//    marks the point invalid; frame = the file's 0-based frame number (first_frame + k). Plus the
//    markers of the marker set (data/markersets/*.toml) that a mapping file builds from the file's
//    labels: the mean of the listed labels, occluded when any of them is.
//  - force_plate_samples: per computable plate and analog sample, the force the body exerts on the
//    plate and its moment about the centre of the plate's working surface (the row's origin), world
//    frame (analysis/io/c3d/force_plates.h gives both in the file's lab frame). A body pushes into the plate
//    (along the plate's +z, which points into it): a plate whose largest normal force points out
//    of it (the file's channels give the reaction on the body, as many amplifiers do) is stored
//    negated, with a warning. A plate more than 2 deg from level in the world frame is warned about.
//    Plates are numbered as in the file (0-based); a plate whose wrench cannot be computed is left
//    out with a warning.
//  - events: `trial_start` at the first frame; every C3D event as `c3d_event` (detail
//    {"context": ..., "label": ...} as JSON); `c3d_import` (detail: JSON with the file and each stored
//    plate's corners in the world frame, so `slb export c3d` can write the plates back as they were).
//  - the trial: task and condition as given, repetition = 1 + the participant's stored trials of
//    that task and condition, status completed, no stop reason, duration = frames / rate.
// Clock: the imported session's clock starts at 0; a file's frame k (first_frame f0) lies at
// t0 + (f0 + k) / rate, its analog sample s at t0 + (f0 * samples_per_frame + s) / analog_rate and
// its events at t0 + time_s (C3D event times count from frame 0 of the file, as frames do), with
// t0 = 0 for the first file and the previous trial's last sample + 1 s, rounded up to a whole
// second, for the next. start_utime = the first frame's time.
// World frame: the file's lab frame unless the map's [frame] says which file axis each world axis
// is (SCHEMA.md: x forward along the belt, y left, z up).
// Every file is read and checked before anything is written; a file that cannot be read, a map
// naming a label the file lacks, or a participant the database does not have is an slb::Error and
// the database is left unchanged.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/model_files.h"
#include "model/study.h"
#include "store/database.h"

namespace slb::ingest {

/// A mapping file (data/markersets/c3d_map_*.toml):
///   marker_set = "markersets/muve.toml"     # optional, relative to slb::DataDir(); the default
///   [frame]                                 # optional: world axis = signed file axis
///   x = "+y"
///   y = "-x"
///   z = "+z"
///   [markers]                               # marker-set name = the file labels it is the mean of
///   RHIP = ["PV1", "PV2"]
struct C3dMap {
  std::string source;  // the file, for messages
  std::string marker_set{model::kMarkerSetFile};
  Eigen::Matrix3d world_from_file{Eigen::Matrix3d::Identity()};           // a proper rotation (det +1)
  std::vector<std::pair<std::string, std::vector<std::string>>> markers;  // in file order
};

/// Reads a mapping file; every target must be a marker of its marker set and the axes a rotation.
/// Errors name the file, the line and the field.
C3dMap LoadC3dMap(const std::filesystem::path& path);

struct C3dImportOptions {
  std::string participant;  // must exist in the database (slb participant add)
  model::Task task{model::Task::kFrontalBow};
  model::Condition condition{model::Condition::kHOnly};
  std::optional<C3dMap> map;
  std::string protocol_name{"c3d_import"};
  std::string software_version;
  /// A file cut short (fewer frames than its header claims): false (the default) refuses it, naming
  /// the byte; true imports the frames present and stores the trial incomplete (stop reason fault).
  bool partial{false};
};

struct C3dTrialImport {
  std::string file;
  std::int64_t trial_id{0};
  int frames{0};
  double point_rate_hz{0.0}, analog_rate_hz{0.0};
  long marker_rows{0}, occluded_rows{0}, plate_rows{0}, rejected_rows{0};
  int plates{0}, events{0};
  std::vector<std::string> warnings;  // the reader's and the import's, each prefixed by nothing
};

struct C3dImportSummary {
  std::int64_t session_id{0};
  std::vector<C3dTrialImport> trials;
};

/// Imports `files` (in order, one trial each) into one new session of `db` (read-write).
C3dImportSummary ImportC3dFiles(const std::vector<std::string>& files, store::Database* db,
                                const C3dImportOptions& options);

}  // namespace slb::ingest
