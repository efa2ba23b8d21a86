// Writing and reading the sample tables with prepared statements (reused for every row).
// SampleInserter is what the Recorder's writer thread uses inside its batched transactions; the
// Read* functions return a trial's stream in time order (utime, then insertion order).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "store/samples.h"
#include "store/sqlite.h"

namespace slb::store {

class SampleInserter {
 public:
  explicit SampleInserter(Connection* db);
  SampleInserter(const SampleInserter&) = delete;
  SampleInserter& operator=(const SampleInserter&) = delete;

  // Each returns false, leaving the database unchanged, when the row violates a constraint
  // (unknown trial_id or marker_id, a value out of its documented range); other failures throw.
  bool Insert(const MocapSample& s);
  bool Insert(const ForcePlateSample& s);
  bool Insert(const TreadmillSample& s);
  bool Insert(const ButtonSample& s);
  bool Insert(const ArmStatusSample& s);
  bool Insert(const ArmCommandSample& s);
  bool Insert(const ControllerSample& s);

 private:
  Statement mocap_;
  Statement force_plate_;
  Statement treadmill_;
  Statement button_;
  Statement arm_status_;
  Statement arm_command_;
  Statement controller_;
};

/// Rows as stored (marker_id, not name).
std::vector<MocapSample> ReadMocap(Connection* db, int64_t trial_id);
/// The trial's motion capture grouped by frame, markers by name (what the analysis wants).
std::vector<MocapFrame> ReadMocapFrames(Connection* db, int64_t trial_id);
std::vector<ForcePlateSample> ReadForcePlate(Connection* db, int64_t trial_id);
std::vector<TreadmillSample> ReadTreadmill(Connection* db, int64_t trial_id);
std::vector<ButtonSample> ReadButton(Connection* db, int64_t trial_id);
std::vector<ArmStatusSample> ReadArmStatus(Connection* db, int64_t trial_id);
std::vector<ArmCommandSample> ReadArmCommand(Connection* db, int64_t trial_id);
std::vector<ControllerSample> ReadController(Connection* db, int64_t trial_id);

/// Rows of `stream` stored for `trial_id`.
int64_t CountSamples(Connection* db, Stream stream, int64_t trial_id);

}  // namespace slb::store
