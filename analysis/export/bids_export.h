// `slb export bids`: a study database as a Motion-BIDS dataset (BIDS 1.9.0, motion modality;
// judged by the bids-validator, tests/tools/bids). Layout:
//   dataset_description.json, README, participants.tsv + participants.json
//   sub-<P>/ses-<S>/sub-<P>_ses-<S>_scans.tsv + .json     one row per file: acq_time, trial, condition
//   sub-<P>/ses-<S>/motion/sub-<P>_ses-<S>_task-<T>_tracksys-<K>_acq-<C>_run-<R>_{motion.tsv,
//       channels.tsv, motion.json}  for K in mocap, forceplates, arms, treadmill, button (those with
//       samples; trial_tables.h says what each holds)
//   .../sub-<P>_ses-<S>_task-<T>_tracksys-mocap_acq-<C>_run-<R>_events.tsv  trial start and end, the
//       stored events of the trial; onsets in s from the first mocap sample (or the trial start)
// Labels: <P> the participant id with everything but letters and digits removed (the stored id is in
// participants.tsv `source_id`), <S> 1, 2, ... the participant's visits in order (a visit: the
// sessions of one protocol that follow each other within 12 h, so a quit and its resume are one
// session), <T> the task (frontalbow, lateralbow), <C> the condition (honly, nocomp, comp), <R> 1,
// 2, ... over the visit's exported trials of that task and condition in the order they ran
// (scans.tsv gives repetition and attempt). Trials that were skipped, superseded by a redo, or have
// no samples are not exported. Paths in the dataset are relative (the database by its file name). acq_time =
// the trial's started_utc plus the file's first sample time after the trial start.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "store/database.h"

namespace slb::analysis::bids {

struct ExportSummary {
  int participants{0};
  int sessions{0};
  int runs{0};                     // exported trials
  int files{0};                    // files written
  std::vector<std::string> notes;  // what was left out and why
};

/// Writes the dataset into `out_dir`, which must not exist or be empty (nothing is overwritten).
/// Throws slb::Error for a non-empty folder, participant ids that map to the same or an empty
/// label, or a file that cannot be written.
/// With `leave_out_damaged` a trial whose streams do not verify (store/digests.h) is left out and
/// named in the notes; without, its DigestMismatch is thrown.
ExportSummary ExportBids(store::Database* db, const std::filesystem::path& out_dir,
                         const std::string& software_version, bool leave_out_damaged = false);

/// Letters and digits of `id` (the BIDS label alphabet); throws slb::Error naming `what` when none.
std::string BidsLabel(const std::string& id, const std::string& what);

}  // namespace slb::analysis::bids
