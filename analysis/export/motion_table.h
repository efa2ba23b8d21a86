// One Motion-BIDS recording of one tracking system (BIDS 1.9, motion): a table of channels
// sampled at common times, and the writers of its three files
//   *_motion.tsv   one column per channel, NO header row (the columns are the rows of
//                  *_channels.tsv, in order), "n/a" for a missing value, and a last LATENCY
//                  column: seconds from the first sample;
//   *_channels.tsv name, component, type, tracked_point, units (REQUIRED) + description;
//   *_motion.json  TaskName, SamplingFrequency (REQUIRED), TrackingSystemName, channel counts per
//                  type, RecordingDuration, SamplingFrequencyEffective, MissingValues.
// Numbers are written with the shortest text that reads back to the same double.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace slb::analysis::bids {

struct Channel {
  std::string name;           // unique within the table
  std::string component;      // x, y, z or n/a
  std::string type;           // POS, VEL, JNTANG, MISC, ... (BIDS restricted keywords)
  std::string tracked_point;  // marker, plate, joint, ...
  std::string units;          // m, N, N.m, deg, m/s, n/a
  std::string description;
};

struct MotionTable {
  std::string tracksys;     // the tracksys-<label> label (alphanumeric)
  std::string system_name;  // TrackingSystemName
  std::string manufacturer, model_name;
  int tracked_points{0};
  std::vector<Channel> channels;
  std::vector<std::int64_t> utime;        // sample times, us (session clock), ascending
  std::vector<std::vector<double>> rows;  // rows[i][c]; NaN is written as n/a

  bool empty() const { return utime.empty(); }
  /// 1e6 / the median step of utime (common/sample_step.h); 0 for fewer than 2 distinct stamps.
  double NominalRateHz() const;
};

/// Writes `stem` + "_motion.tsv", "_channels.tsv", "_motion.json" (stem = directory / the file
/// name without the suffix). `task_name` goes to TaskName, `task_description` to TaskDescription.
void WriteMotionTable(const MotionTable& table, const std::filesystem::path& stem,
                      const std::string& task_name, const std::string& task_description);

/// A BIDS TSV table: header + rows, cells as given (callers write "n/a" for missing values), by
/// the one delimited-table writer (analysis/io/csv.h, Delimited::kTsv).
void WriteTsv(const std::filesystem::path& path, const std::vector<std::string>& header,
              const std::vector<std::vector<std::string>>& rows);

/// The cell text of a number: shortest round-trip form, "n/a" for NaN or infinity.
std::string Cell(double value);

}  // namespace slb::analysis::bids
