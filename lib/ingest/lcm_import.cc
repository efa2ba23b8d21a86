#include "ingest/lcm_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <set>
#include <type_traits>

#include "comm/channels.h"
#include "comm/lcm_log.h"
#include "comm/message_auth.h"
#include "comm/plausible.h"
#include "comm/safe_decode.h"
#include "comm/trial_wire.h"
#include "common/error.h"
#include "common/text.h"
#include "lab/wire_record.h"
#include "model/study.h"
#include "slb_lcm/trial_event_t.hpp"
#include "store/completeness.h"
#include "store/sample_io.h"

namespace slb::ingest {
namespace {

constexpr long kRowsPerCommit = 20000;  // batched transactions (FACTS §7)

// With the lab key: the event's MAC and sequence number verified and its trailer removed.
bool Authentic(comm::MessageAuth* auth, comm::LcmLogEvent* e) {
  std::size_t n = 0;
  if (!auth->Verify(e->channel, e->data.data(), e->data.size(), &n)) return false;
  e->data.resize(n);
  return true;
}

// Decodes a log event's payload as a subscription does (comm/safe_decode.h): size, layout, decode.
template <typename Message>
bool Decode(const comm::LcmLogEvent& e, Message* m, std::string* why) {
  return comm::SafeDecode(e.data.data(), e.data.size(), comm::FixedSizeOf<Message>(), m, why);
}

std::string At(const comm::LcmLogEvent& e) {
  return "event " + std::to_string(e.eventnum) + " (" + e.channel + ", byte " + std::to_string(e.offset) + ")";
}

// The importer's state while it walks the log once.
class Importer {
 public:
  Importer(const std::string& path, store::Database* db, const LcmImportOptions& options,
           LcmImportSummary* summary)
      : path_(path), db_(db), options_(options), summary_(summary) {}

  void OnTrialEvent(const comm::LcmLogEvent& e) {
    slb_lcm::trial_event_t m;
    std::string why;
    if (!Decode(e, &m, &why)) return Malformed(e, "trial_event_t: " + why);
    if (m.kind == comm::kEventTrialStart) {
      const std::optional<comm::TrialStart> start = comm::FromMessage(m, &why);
      if (!start) return Malformed(e, why);
      if (open_) EndTrial(m.utime, std::nullopt, "a new trial_start came before trial_end");
      pending_.reset();
      if (start->participant != options_.participant) {
        ++summary_->other_participant_trials;
        return;
      }
      pending_ = *start;
    } else if (m.kind == comm::kEventTreadmillOn) {
      if (!pending_ || pending_->trial != m.trial) return;  // another participant's trial, or no start seen
      BeginTrial(*pending_, m.utime);
      pending_.reset();
    } else if (m.kind == comm::kEventTrialEnd) {
      if (!open_ || open_->index != m.trial) {
        if (pending_ && pending_->trial == m.trial)  // announced, never started: nothing was recorded
          summary_->problems.push_back(At(e) + ": trial " + std::to_string(m.trial) + " ended (" + m.detail +
                                       ") before its treadmill_on; not imported");
        pending_.reset();
        return;
      }
      const std::optional<model::StopReason> reason = model::ParseStopReason(m.detail);
      if (!reason) {
        Malformed(e, "trial_end detail: unknown stop reason '" + Escaped(m.detail) + "', expected one of " +
                         model::StopReasonWords());
      }
      EndTrial(m.utime, reason, reason ? "" : "unknown stop reason '" + m.detail + "'");
    }
  }

  /// The sender of the event being handled: the lab key's sender id (0: no key, unknown).
  void SetSender(std::uint64_t sender_id) { sender_ = comm::MessageOrigin{sender_id, 0}; }

  // A sample of `stream`: refused (counted by the tally as the receiver's refusals are) when it does
  // not decode or `convert` finds it implausible; `convert` calls Take before it stores anything.
  template <typename Message, typename Convert>
  void OnSample(const comm::LcmLogEvent& e, store::Stream stream, Convert convert) {
    if (!open_) return;
    Message m;
    std::string why;
    if (!Decode(e, &m, &why)) {
      tally_.Refused(stream, lab::Refusal::kMalformed);
      return Malformed(e, why);
    }
    last_sample_utime_ = std::max(last_sample_utime_, m.utime);
    why_.clear();
    if (!convert(m)) {
      tally_.Refused(stream, why_.empty() ? lab::Refusal::kMalformed : lab::Refusal::kImplausible);
      Malformed(e, why_.empty() ? "values out of range or not finite" : why_ + " (comm/plausible.h)");
    }
  }
  // A checked message of `stream`, unit `index`, stamped `utime`: stored, or (a duplicate, a second
  // sender's) counted by the tally and left out, as the live recorder does.
  bool Take(store::Stream stream, int index, std::int64_t utime) {
    return tally_.Arrived(stream, sender_, index, utime) == lab::StreamTally::Verdict::kRecord;
  }

  void OnMocap(const comm::LcmLogEvent& e) {
    OnSample<slb_lcm::mocap_frame_t>(e, store::Stream::kMocap, [&](const slb_lcm::mocap_frame_t& m) {
      // The live recorder's bounds (comm/plausible.h) on the frame as sent.
      model::MarkerFrame frame(m.num_markers);
      for (int i = 0; i < m.num_markers; ++i) {
        frame.occluded[static_cast<std::size_t>(i)] = m.occluded[static_cast<std::size_t>(i)] ? 1 : 0;
        for (int c = 0; c < 3; ++c)
          frame.position(c, i) = m.position[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)];
      }
      if (!comm::PlausibleMarkers(frame, bounds_, &why_)) return false;
      const auto id = [&](const std::string& name) {
        auto it = marker_ids_.find(name);
        if (it == marker_ids_.end()) it = marker_ids_.emplace(name, db_->MarkerId(name)).first;
        return it->second;
      };
      if (!lab::ToSamples(m, open_->trial_id, m.utime, id, &mocap_rows_)) return false;
      if (!Take(store::Stream::kMocap, 0, m.utime)) return true;
      for (const store::MocapSample& s : mocap_rows_) Insert(s, e.channel);
      return true;
    });
  }
  template <typename Message, typename Row>
  void OnSimple(const comm::LcmLogEvent& e, store::Stream stream) {
    OnSample<Message>(e, stream, [&](const Message& m) {
      Row row;
      if (!lab::ToSample(m, open_->trial_id, m.utime, &row)) return false;
      if constexpr (std::is_same_v<Row, store::ForcePlateSample>) {  // the live recorder's bounds
        model::PlateReading r;
        r.force_n = model::Vec3(row.force_n[0], row.force_n[1], row.force_n[2]);
        r.moment_nm = model::Vec3(row.moment_nm[0], row.moment_nm[1], row.moment_nm[2]);
        r.origin_m = model::Vec3(row.origin_m[0], row.origin_m[1], row.origin_m[2]);
        if (!comm::PlausiblePlate(r, bounds_, &why_)) return false;
      }
      int index = 0;  // the plate or arm (ToSample has checked its range)
      if constexpr (std::is_same_v<Message, slb_lcm::force_plate_t>) index = m.plate;
      if constexpr (std::is_same_v<Message, slb_lcm::arm_status_t> ||
                    std::is_same_v<Message, slb_lcm::arm_command_t>)
        index = m.arm;
      if (!Take(stream, index, m.utime)) return true;
      Insert(row, e.channel);
      return true;
    });
  }
  void OnTreadmillStatus(const comm::LcmLogEvent& e) {
    OnSample<slb_lcm::treadmill_t>(e, store::Stream::kTreadmill, [&](const slb_lcm::treadmill_t& m) {
      store::TreadmillSample row;
      if (!comm::PlausibleBelt(m.belt_speed, bounds_, &why_)) return false;
      if (!lab::ToSample(m, belt_command_mps_, open_->trial_id, m.utime, &row)) return false;
      if (!Take(store::Stream::kTreadmill, 0, m.utime)) return true;
      Insert(row, e.channel);
      return true;
    });
  }
  void OnTreadmillCommand(const comm::LcmLogEvent& e) {
    slb_lcm::treadmill_t m;
    std::string why;
    if (!Decode(e, &m, &why)) return Malformed(e, "treadmill_t: " + why);
    if (!std::isfinite(m.belt_speed)) return Malformed(e, "belt speed not finite");
    belt_command_mps_ = m.belt_speed;
  }

  // The log ended: a trial still open was cut short at its last sample (message time stamps, the
  // lab's clock; the logger's own receive times are another clock).
  void Finish(const std::string& damage) {
    if (open_)
      EndTrial(std::max(open_->t0, last_sample_utime_), std::nullopt,
               damage.empty() ? "the log ends before its trial_end" : "the log is damaged at " + damage);
  }

 private:
  struct OpenTrial {
    int index{0};
    std::int64_t trial_id{0}, t0{0};
    model::Task task{model::Task::kFrontalBow};
    model::Condition condition{model::Condition::kHOnly};
  };

  void Malformed(const comm::LcmLogEvent& e, const std::string& why) {
    ++summary_->channels[e.channel].malformed;
    summary_->problems.push_back(At(e) + ": " + why);
  }

  void BeginTrial(const comm::TrialStart& start, std::int64_t t0) {
    if (summary_->session_id == 0) {
      if (!db_->GetParticipant(options_.participant)) {
        db_->AddParticipant(
            {options_.participant, start.height_m, start.mass_kg, std::nullopt, std::nullopt, ""});
        summary_->participant_created = true;
      }
      store::SessionInfo info;
      info.participant_id = options_.participant;
      info.protocol_name = options_.protocol_name;
      info.protocol_toml = "";
      info.software_version = options_.software_version;
      info.lab_backend = "lcm_log";
      info.seed = static_cast<std::int64_t>(start.seed);
      summary_->session_id = db_->CreateSession(info);
      db_->AddEvent(summary_->session_id, std::nullopt, t0, model::EventKind::kLcmImport, "from " + path_);
    }
    store::TrialSpec spec;
    spec.session_id = summary_->session_id;
    spec.idx = start.trial;
    spec.task = start.task;
    spec.condition = start.condition;
    spec.repetition = ++repetitions_[{start.task, start.condition}];
    spec.attempt = ++attempts_[start.trial];
    spec.start_utime = t0;
    open_ = OpenTrial{start.trial, db_->StartTrial(spec), t0, start.task, start.condition};
    summary_->trial_ids.push_back(open_->trial_id);
    db_->AddEvent(summary_->session_id, open_->trial_id, t0, model::EventKind::kTrialStart,
                  std::string(model::TaskName(start.task)) + " " + std::string(model::ConditionName(start.condition)) +
                      " " + std::to_string(spec.repetition) + " attempt " +
                      std::to_string(spec.attempt) + " (lcm log)");
    writer_.emplace(db_);
    mocap_and_plate_rows_ = 0;
    tally_.Begin(start.condition, options_.num_plates, options_.num_arms, t0);
  }

  void EndTrial(std::int64_t end_utime, std::optional<model::StopReason> reason, const std::string& problem) {
    writer_->Finish();
    writer_.reset();
    rows_in_tx_ = 0;
    std::optional<double> duration_s = std::max<std::int64_t>(0, end_utime - open_->t0) * 1e-6;
    // Nothing is completed that is not whole: no samples, or a duration no trial has (a flipped bit).
    std::string why;
    std::string problems = problem;
    auto add = [&problems](const std::string& p) { problems += (problems.empty() ? "" : "; ") + p; };
    if (!comm::PlausibleDuration(*duration_s, bounds_, &why)) {
      add(why + " (trial_end " + std::to_string(end_utime) + " us, treadmill_on " + std::to_string(open_->t0) +
          " us): duration not stored");
      duration_s.reset();
      reason.reset();
    }
    if (mocap_and_plate_rows_ == 0) {
      add("no motion-capture or force-plate sample stored");
      reason.reset();
    }
    // Each stream counted as live (stream_tally.h), against the rows now committed.
    const std::int64_t trial_id = open_->trial_id;
    const std::vector<store::StreamCompleteness> completeness = tally_.Finish(
        duration_s.value_or(0.0), end_utime,
        [&](store::Stream s) { return store::CountStoredMessages(db_, s, trial_id); }, options_.completeness);
    std::string not_whole = store::NotWholeText(completeness);
    if (!tally_.second_sender().empty())
      not_whole +=
          (not_whole.empty() ? "" : "; ") + std::string("a second sender of ") + tally_.second_sender();
    if (!not_whole.empty()) add("not whole: " + not_whole);
    const model::StopReason r = reason.value_or(model::StopReason::kFault);
    char after[64];
    std::snprintf(after, sizeof after, "after %.3f s", duration_s.value_or(0.0));
    std::string detail = duration_s ? after : "duration unknown";
    if (!problems.empty()) {
      detail += "; " + problems;
      summary_->problems.push_back("trial " + std::to_string(open_->trial_id) + ": " + problems);
    }
    db_->AddEvent(summary_->session_id, open_->trial_id, end_utime, r, detail);
    const model::TrialStatus status =
        reason ? model::StatusFor(r, not_whole.empty()) : model::TrialStatus::kIncomplete;
    db_->FinishTrial(trial_id, status, r, duration_s, &completeness);
    summary_->trials.push_back(TrialImport{trial_id, status, not_whole});
    mocap_and_plate_rows_ = 0;
    open_.reset();
  }

  template <typename Row>
  void Insert(const Row& row, const std::string& channel) {
    if (!writer_->Insert(row)) {
      ++summary_->channels[channel].malformed;
      return;
    }
    ++summary_->channels[channel].stored;
    if constexpr (std::is_same_v<Row, store::MocapSample> || std::is_same_v<Row, store::ForcePlateSample>) {
      ++mocap_and_plate_rows_;
    }
    if (++rows_in_tx_ >= kRowsPerCommit) {
      writer_->Commit();
      rows_in_tx_ = 0;
    }
  }

  std::string path_;
  store::Database* db_;
  const LcmImportOptions& options_;
  LcmImportSummary* summary_;
  std::optional<store::SampleWriter> writer_;  // the open trial's rows, committed every kRowsPerCommit
  long rows_in_tx_{0};
  std::optional<comm::TrialStart> pending_;
  std::optional<OpenTrial> open_;
  std::map<std::pair<model::Task, model::Condition>, int> repetitions_;
  std::map<int, int> attempts_;
  std::map<std::string, std::int64_t> marker_ids_;
  std::vector<store::MocapSample> mocap_rows_;
  double belt_command_mps_{0.0};
  std::int64_t last_sample_utime_{0};  // the latest message time stamp of the open trial
  long mocap_and_plate_rows_{0};       // of the open trial
  const comm::PlausibleBounds bounds_;
  lab::StreamTally tally_;        // the open trial's streams, counted as the live runner counts them
  comm::MessageOrigin sender_{};  // of the event being handled
  std::string why_;
};

}  // namespace

LcmImportSummary ImportLcmLog(const std::string& log_path, store::Database* db,
                              const LcmImportOptions& options) {
  if (options.participant.empty()) throw Error("the participant to import is empty");
  RequirePrintable(options.participant, "--participant");
  // Pass 1: is this an LCM log, and does it hold trials of the participant?
  std::set<std::string> participants;
  long events = 0;
  {
    comm::LcmLogReader log(log_path);
    comm::LcmLogEvent e;
    std::optional<comm::MessageAuth> auth;
    if (options.key) auth.emplace(*options.key);
    while (log.Next(&e) == comm::LcmLogReader::Status::kEvent) {
      ++events;
      if (e.channel != comm::kTrialEventChannel) continue;
      if (auth && !Authentic(&*auth, &e)) continue;
      slb_lcm::trial_event_t m;
      std::string why;
      if (!Decode(e, &m, &why) || m.kind != comm::kEventTrialStart) continue;
      if (const auto start = comm::FromMessage(m, nullptr)) participants.insert(start->participant);
    }
    if (events == 0)
      throw Error(log_path + ": no LCM log event could be read (not an lcm-logger file, or empty" +
                  (log.damage().empty() ? std::string(")") : "; " + log.damage() + ")"));
    if (!log.damage().empty() && !options.partial)
      throw Error(log_path + ": damaged at " + log.damage() + " (after " + std::to_string(events) +
                  " readable events); nothing imported (--partial imports the events before the damage, the "
                  "trial it cuts stored incomplete)");
  }
  if (!participants.count(options.participant)) {
    std::string list;
    for (const auto& p : participants) list += (list.empty() ? "" : ", ") + p;
    throw Error(log_path + ": no trial of participant '" + options.participant + "' (" +
                std::to_string(events) +
                " events; trial_start events name: " + (list.empty() ? "none" : list) + ")");
  }

  // Pass 2: the trials and their samples.
  LcmImportSummary summary;
  Importer importer(log_path, db, options, &summary);
  comm::LcmLogReader log(log_path);
  comm::LcmLogEvent e;
  std::optional<comm::MessageAuth> auth;
  if (options.key) auth.emplace(*options.key);
  while (log.Next(&e) == comm::LcmLogReader::Status::kEvent) {
    ++summary.events;
    ++summary.channels[e.channel].messages;
    if (auth && !Authentic(&*auth, &e)) {
      ++summary.channels[e.channel].unauthentic;
      summary.problems.push_back(At(e) + ": " + comm::AuthFaultKey(auth->last_fault()) +
                                 " (the lab key refused it): left out");
      continue;
    }
    importer.SetSender(auth ? auth->last_sender() : 0);
    const std::string& c = e.channel;
    if (c == comm::kTrialEventChannel)
      importer.OnTrialEvent(e);
    else if (c == comm::kMocapChannel)
      importer.OnMocap(e);
    else if (c == comm::kForcePlateChannel)
      importer.OnSimple<slb_lcm::force_plate_t, store::ForcePlateSample>(e, store::Stream::kForcePlate);
    else if (c == comm::kTreadmillStatusChannel)
      importer.OnTreadmillStatus(e);
    else if (c == comm::kTreadmillCommandChannel)
      importer.OnTreadmillCommand(e);
    else if (c == comm::kButtonChannel)
      importer.OnSimple<slb_lcm::button_t, store::ButtonSample>(e, store::Stream::kButton);
    else if (c == comm::kArmStatusChannel)
      importer.OnSimple<slb_lcm::arm_status_t, store::ArmStatusSample>(e, store::Stream::kArmStatus);
    else if (c == comm::kArmCommandChannel)
      importer.OnSimple<slb_lcm::arm_command_t, store::ArmCommandSample>(e, store::Stream::kArmCommand);
    else if (c == comm::kControllerStatusChannel)
      importer.OnSimple<slb_lcm::controller_status_t, store::ControllerSample>(e, store::Stream::kController);
  }
  summary.damage = log.damage();
  if (!summary.damage.empty()) summary.problems.push_back("the log is damaged at " + summary.damage);
  importer.Finish(summary.damage);
  if (summary.session_id == 0)
    throw Error(log_path + ": no trial of participant '" + options.participant +
                "' starts (a trial_start followed by its treadmill_on): nothing imported (" +
                std::to_string(summary.events) + " events; a log in the wrong order?)");
  db->EndSession(summary.session_id);
  return summary;
}

}  // namespace slb::ingest
