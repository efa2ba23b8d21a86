// Trials in a lab of separate processes over LCM (`slb session run --lab lcm`): the lab (slb-lab
// --session, or the real lab's device bridges), the controller (slb-controller --session) and this
// executor, which is the runner's side and the recorder: it announces the trial (trial_start, see
// lib/comm/trial_wire.h), waits for the lab (lab_ready) and, in Comp, for the controller to be
// active, starts the belt, records every stream it hears into the database, watches the stop rules
// on the button channel and the time limit on the wall clock, stops the belt and ends the trial.
//
// Time: stored samples are on the session clock, plan.clock_origin_us + the time since the belt
// command; the messages' own time stamps (wall clock, µs) minus the wall clock of that command.
// Faults (the trial ends with stop reason "fault" and a detail saying which): a "fault" event for
// the trial from one of the lab's processes at any point (its detail: e.g. slb-controller's Kortex
// driver naming the arm's address); no lab_ready within lab_timeout_s; in Comp no active controller status within controller_timeout_s; during the trial
// no message from the lab, or in Comp from the controller, for silence_s.
// Trust and liveness (comm/bus_trust.h): one session nonce per executor, a fresh nonce per trial on
// every event and belt command, runner_alive every 20 ms from trial_start to trial_end (the lab
// stops the belt and the controller holds the arms when it stops), and the belt-off command
// repeated until this trial's treadmill status confirms the belt at rest (at most 2 s, else the
// outcome says so).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "comm/bus_trust.h"
#include "comm/lab_key.h"
#include "lab/stream_tally.h"
#include "lab/trial_executor.h"
#include "model/anthropometrics.h"
#include "model/backpack.h"
#include "model/marker_set.h"

namespace slb::comm {
class Subscriptions;
class Bus;
}  // namespace slb::comm
namespace slb_lcm {
class clock_sync_t;
}  // namespace slb_lcm

namespace slb::lab {

struct LcmTrialOptions {
  std::string lcm_url;             // empty: comm::kDefaultLcmUrl
  bool allow_lcm_ttl{false};       // take a udpm URL with ttl > 0 (with a warning); else refused
  comm::LabKeyChoice lab_key;      // the key of the bus it opens (comm/lab_key.h; a given bus has its own)
  std::uint64_t seed{1};           // told to the virtual lab with every trial (a real lab ignores it)
  std::filesystem::path data_dir;  // empty: slb::DataDir() (marker set and model for the live line)
  double lab_timeout_s{3.0};
  double controller_timeout_s{3.0};
  double silence_s{0.5};
  double preflight_s{3.0};  // the lab and the controller say lab_idle / controller_idle once a second
  CompletenessRules completeness;  // when a stream is not whole (stream_tally.h)
};

class LcmTrialExecutor final : public TrialExecutor {
 public:
  /// Opens options.lcm_url; throws slb::Error when LCM cannot be opened on the URL.
  explicit LcmTrialExecutor(const LcmTrialOptions& options);
  /// Runs on `bus` (not owned; it must outlive the executor), e.g. a memq:// bus whose other
  /// subscribers play the lab in a test; options.lcm_url is then only named in messages.
  LcmTrialExecutor(const LcmTrialOptions& options, comm::Bus* bus);
  ~LcmTrialExecutor() override;
  TrialOutcome Run(const TrialPlan& plan, const store::Participant& participant, std::int64_t trial_id,
                   store::Database* database, store::Recorder* recorder,
                   const std::function<void(const LiveStatus&)>& live, const std::atomic<bool>* abort) override;
  std::string backend() const override { return "lcm"; }
  /// The idle lab (its lab_idle event, 1 Hz, comm/trial_wire.h) and, before a Comp trial, the
  /// idle controller (controller_idle): heard within the last 1.5 s, or within preflight_s from now.
  std::string Preflight(const TrialPlan* next) override;
  /// Messages the lab key refused so far (0 without a key; comm/message_auth.h).
  std::uint64_t Unauthentic() const;

  struct Receiver;  // the subscriptions and the open trial's state (lcm_trial.cc)
  class Trial;      // one run of a plan: announce, wait, run, stop (lcm_trial.cc)

 private:
  // A lab process's clock request answered with this process's times (comm/clock_exchange.h).
  void AnswerClock(const slb_lcm::clock_sync_t& request);
  // Between trials (while the runner waits at its prompt or rests) a thread keeps handling the bus
  // it opened (not a bus it is given): the processes' clock requests are answered at once (their
  // offset to this clock stays known within its bound), and their idle beacons are heard. One
  // thread handles the bus at a time: Run and Preflight take it (BusTurn), the idle thread only
  // while nobody else wants it.
  void IdleLoop();
  std::unique_lock<std::mutex> BusTurn();

  LcmTrialOptions options_;
  std::unique_ptr<comm::Bus> own_bus_;  // the bus opened on options.lcm_url (none when given one)
  comm::Bus* bus_;  // its LCM publishes; it reads the datagrams itself (comm/bus.h)
  comm::Stamp stamp_;  // the session nonce (drawn per executor), the trial's nonce, the sequence
  model::MarkerSet markers_;
  model::BackpackModel backpack_;
  model::AnthropometricTable anthropometrics_;
  std::unique_ptr<Receiver> receiver_;
  static constexpr std::int64_t kStaleAnswerGapUs = 10000;
  std::int64_t last_stale_answer_us_{0};
  std::uint64_t dropped_before_{0}, refused_before_{0}, unauthentic_before_{0};  // the counts before this trial (its share is the rest)
  std::unique_ptr<comm::Subscriptions> subs_;  // unsubscribed before the receiver goes
  std::mutex bus_mutex_;
  std::atomic<int> bus_wanted_{0};
  std::atomic<bool> stop_idle_{false};
  std::thread idle_;  // started last in the constructor, joined first in the destructor
};

}  // namespace slb::lab
