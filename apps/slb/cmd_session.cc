// slb session run|status: run (or resume) a study protocol for one participant, and show where
// a participant stands. The rules (sessions, redo, skip, resume) are lib/protocol's README.
#include <signal.h>

#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "common/data_file.h"
#include "common/error.h"
#include "protocol/operator_console.h"
#include "protocol/progress.h"
#include "protocol/protocol.h"
#include "protocol/session_runner.h"
#include "store/database.h"
#include "store/recorder.h"
#if __has_include("protocol/sim_trial.h")
#include "protocol/sim_trial.h"
#define SLB_HAVE_SIM_TRIAL 1
#endif
#if __has_include("protocol/lcm_trial.h")
#include "protocol/lcm_trial.h"
#define SLB_HAVE_LCM_TRIAL 1
#endif

namespace po = boost::program_options;

namespace {

constexpr const char* kUsage =
    "usage: slb session run    --db FILE --participant ID [--protocol FILE] [--lab sim|lcm] [--lcm-url URL]\n"
    "                          [--fast] [--yes] [--seed S]\n"
    "       slb session status --db FILE --participant ID [--protocol FILE] [--json]\n"
    "\n"
    "  run     runs the protocol's trials for the participant, resuming at the first trial that\n"
    "          is not done (completed or skipped) in any earlier session of this protocol.\n"
    "          Before each trial: Enter = start, r = redo the previous trial (the earlier attempt\n"
    "          is superseded), s = skip (stored as skipped), n = leave it for a later run, q = quit\n"
    "          (resume later with the same command). Ctrl-C during a trial aborts it.\n"
    "          --protocol  default: protocols/balance_study.toml\n"
    "          --lab       sim (the virtual lab in this process, default) or lcm (the lab's\n"
    "                      processes over LCM: slb-lab --session and slb-controller --session,\n"
    "                      or the real lab's bridges; this process records every stream)\n"
    "          --lcm-url   LCM URL of the lcm lab (default udpm://239.255.76.67:7667?ttl=0)\n"
    "          --fast      do not pace the virtual lab, the countdown and the rest at real time\n"
    "          --yes       no questions: start every trial; after a fault retry once, then go on\n"
    "          --seed      random seed of the virtual lab (default 1), stored with the session\n"
    "          exit 0 when the protocol is done or the operator quit, 1 when trials remain after\n"
    "          faults, 2 for bad input (the database is left unchanged)\n"
    "  status  one line per protocol trial with its latest attempt; --json prints one object\n"
    "          {participant, protocol, total, completed, skipped, incomplete, remaining, trials}\n"
    "          where remaining = total - completed - skipped and incomplete counts the trials\n"
    "          not done that were attempted. --protocol default: the protocol stored with the\n"
    "          participant's latest session, else protocols/balance_study.toml\n";

struct Parsed {
  po::variables_map vm;
};

Parsed Parse(const std::vector<std::string>& args, const po::options_description& desc) {
  Parsed out;
  try {
    po::store(po::command_line_parser(args).options(desc).run(), out.vm);
    po::notify(out.vm);
  } catch (const po::error& e) {
    throw slb::Error(std::string(e.what()) + " (slb session --help)");
  }
  return out;
}

std::uint64_t ParseSeed(const std::string& text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw slb::Error("--seed: '" + text + "' is not a non-negative integer");
  }
  return value;
}

std::filesystem::path DefaultProtocol() { return slb::ProtocolsDir() / "balance_study.toml"; }

void RequireDatabaseFile(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    throw slb::Error(path + ": no such database (create it and add participants with `slb participant add`)");
  }
}

std::string Describe(const slb::protocol::TrialPlan& plan) {
  return plan.task + " / " + plan.condition + " / trial " + std::to_string(plan.repetition) + " of " +
         std::to_string(plan.repetitions);
}

// Ctrl-C during a trial sets the runner's abort flag.
std::atomic<bool> g_abort{false};
extern "C" void OnInterrupt(int) { g_abort.store(true); }

// The terminal: prompts, countdown, a live status line (\r-updated) and the result.
class TerminalConsole : public slb::protocol::OperatorConsole {
 public:
  TerminalConsole(const slb::protocol::Protocol& protocol, bool ask) : protocol_(protocol), ask_(ask) {}

  slb::protocol::OperatorAction Decide(const slb::protocol::OperatorPrompt& p) override {
    using A = slb::protocol::OperatorAction;
    if (p.plan == nullptr) {
      if (!ask_) return A::kQuit;
      std::printf("\nall %d trials done. r = redo trial %d, Enter = finish > ", p.total, *p.redo_index + 1);
      std::fflush(stdout);
      std::string line;
      if (std::getline(std::cin, line) && line == "r") return A::kRedo;
      return A::kQuit;
    }
    const auto& plan = *p.plan;
    std::printf("\n[%d/%d] %s (attempt %d)   %d of %d done\n", plan.index + 1, p.total, Describe(plan).c_str(),
                p.attempt, p.done, p.total);
    for (const auto& task : protocol_.tasks) {
      if (task.name == plan.task && !task.stance.empty()) std::printf("  stance: %s\n", task.stance.c_str());
    }
    if (p.faults_in_a_row > 0) {
      std::printf("  the last attempt faulted (%d in a row): %s\n", p.faults_in_a_row, p.last_fault.c_str());
    }
    if (!ask_) {
      const A a = auto_.Decide(p);
      std::printf("  --yes: %s\n", a == A::kStart ? "start" : a == A::kNext ? "leave for a later run" : "quit");
      return a;
    }
    for (;;) {
      std::printf("  Enter = start%s, s = skip, n = later, q = quit > ",
                  p.redo_index ? (", r = redo trial " + std::to_string(*p.redo_index + 1)).c_str() : "");
      std::fflush(stdout);
      std::string line;
      if (!std::getline(std::cin, line)) {
        std::printf("\n  end of input: quit\n");
        return A::kQuit;
      }
      if (line.empty()) return A::kStart;
      if (line == "r" && p.redo_index) return A::kRedo;
      if (line == "s") return A::kSkip;
      if (line == "n") return A::kNext;
      if (line == "q") return A::kQuit;
      std::printf("  '%s'? ", line.c_str());
    }
  }
  void OnCountdown(const slb::protocol::TrialPlan&, int left) override {
    std::printf("\r  starting in %d ", left);
    std::fflush(stdout);
  }
  void OnTrialStarted(const slb::protocol::TrialPlan&, std::int64_t trial_id, int attempt) override {
    std::printf("\r  running (trial id %lld, attempt %d; Ctrl-C aborts)\n", static_cast<long long>(trial_id), attempt);
    std::fflush(stdout);
    g_abort.store(false);
    ::signal(SIGINT, OnInterrupt);
  }
  void OnLive(const slb::protocol::LiveStatus& s) override {
    std::printf("\r  t %5.2f s  belt %+6.3f m/s  button %-4s  CoM-SUP %6.1f mm  controller %-9s", s.t_s,
                s.belt_speed_mps, s.button_pressed ? "down" : "up", 1000.0 * s.com_sup_m, s.controller_state.c_str());
    std::fflush(stdout);
  }
  void OnTrialFinished(const slb::protocol::TrialPlan&, const slb::protocol::TrialResult& r) override {
    ::signal(SIGINT, SIG_DFL);
    std::printf("\n  -> %s: %s after %.3f s%s%s\n", r.status, slb::store::ToString(r.outcome.reason),
                r.outcome.duration_s, r.outcome.detail.empty() ? "" : ": ", r.outcome.detail.c_str());
    std::fflush(stdout);
  }
  void OnSkipped(const slb::protocol::TrialPlan& plan) override {
    std::printf("  skipped %s\n", Describe(plan).c_str());
  }
  void OnMessage(const std::string& text) override { std::printf("  %s\n", text.c_str()); }

 private:
  const slb::protocol::Protocol& protocol_;
  bool ask_;
  slb::protocol::AutoOperator auto_;
};

std::unique_ptr<slb::protocol::TrialExecutor> MakeExecutor(const std::string& lab, bool fast, std::uint64_t seed,
                                                           const std::string& lcm_url) {
  if (lab == "sim") {
#ifdef SLB_HAVE_SIM_TRIAL
    slb::protocol::SimTrialOptions options;
    options.data_dir = slb::DataDir();
    options.real_time = !fast;
    options.seed = seed;
    return std::make_unique<slb::protocol::SimTrialExecutor>(options);
#else
    (void)fast;
    (void)seed;
    throw slb::Error("--lab sim is not available in this build");
#endif
  }
  if (lab == "lcm") {
#ifdef SLB_HAVE_LCM_TRIAL
    if (fast) throw slb::Error("--fast: the lcm lab runs in real time (--fast is for --lab sim)");
    slb::protocol::LcmTrialOptions options;
    options.lcm_url = lcm_url;
    options.seed = seed;
    options.data_dir = slb::DataDir();
    return std::make_unique<slb::protocol::LcmTrialExecutor>(options);
#else
    (void)lcm_url;
    throw slb::Error("--lab lcm is not available yet in this build");
#endif
  }
  throw slb::Error("--lab: '" + lab + "' is not a lab (expected sim or lcm)");
}

int RunSession(const std::vector<std::string>& args) {
  po::options_description desc("slb session run");
  desc.add_options()("db", po::value<std::string>()->required(), "database file")(
      "participant", po::value<std::string>()->required(), "participant id")(
      "protocol", po::value<std::string>(), "protocol file")("lab", po::value<std::string>()->default_value("sim"),
                                                            "sim or lcm")(
      "lcm-url", po::value<std::string>()->default_value(""), "LCM URL (lcm lab)")("fast", "do not pace at real time")(
      "yes", "no questions")("seed", po::value<std::string>()->default_value("1"), "virtual lab seed");
  const Parsed p = Parse(args, desc);
  const std::string db_path = p.vm["db"].as<std::string>();
  const std::string participant = p.vm["participant"].as<std::string>();
  const std::uint64_t seed = ParseSeed(p.vm["seed"].as<std::string>());
  const bool fast = p.vm.count("fast") > 0;
  const bool yes = p.vm.count("yes") > 0;
  const std::filesystem::path protocol_path =
      p.vm.count("protocol") ? std::filesystem::path(p.vm["protocol"].as<std::string>()) : DefaultProtocol();
  // Everything that can be refused is checked before the database is opened for writing.
  const slb::protocol::Protocol protocol = slb::protocol::LoadProtocol(protocol_path);
  RequireDatabaseFile(db_path);
  {
    slb::store::OpenOptions ro;
    ro.read_only = true;
    slb::store::Database check(db_path, ro);
    if (!check.GetParticipant(participant)) {
      throw slb::Error(db_path + ": no participant '" + participant + "' (add it with `slb participant add`)");
    }
    slb::protocol::ReadProgress(&check, participant, protocol);  // the stored trials fit the protocol
  }
  auto executor = MakeExecutor(p.vm["lab"].as<std::string>(), fast, seed, p.vm["lcm-url"].as<std::string>());

  slb::store::Database db(db_path);
  slb::store::Recorder recorder(&db);
  TerminalConsole console(protocol, !yes);
  slb::protocol::RunnerOptions options;
  options.real_time = !fast;
  options.seed = static_cast<std::int64_t>(seed);
  options.abort = &g_abort;
  slb::protocol::SessionRunner runner(&db, &recorder, executor.get(), &console, options);
  std::printf("%s: protocol %s (%s), participant %s, lab %s\n", db_path.c_str(), protocol.name.c_str(),
              protocol_path.string().c_str(), participant.c_str(), executor->backend().c_str());
  const slb::protocol::RunSummary s = runner.Run(protocol, participant);
  recorder.Close();
  std::printf("\nsession %lld: %d trial(s) run, %d completed, %d faulted, %d aborted, %d skipped, %d redone; "
              "%d recovered as incomplete; %d remaining%s\n",
              static_cast<long long>(s.session_id), s.trials_run, s.completed, s.faults, s.aborted, s.skipped,
              s.redos, s.recovered, s.remaining, s.quit ? " (quit; run the same command to resume)" : "");
  return (s.remaining == 0 || s.quit) ? 0 : 1;
}

int Status(const std::vector<std::string>& args) {
  po::options_description desc("slb session status");
  desc.add_options()("db", po::value<std::string>()->required(), "database file")(
      "participant", po::value<std::string>()->required(), "participant id")("protocol", po::value<std::string>(),
                                                                           "protocol file")("json", "JSON output");
  const Parsed p = Parse(args, desc);
  const std::string db_path = p.vm["db"].as<std::string>();
  const std::string participant = p.vm["participant"].as<std::string>();
  RequireDatabaseFile(db_path);
  slb::store::OpenOptions ro;
  ro.read_only = true;
  slb::store::Database db(db_path, ro);
  if (!db.GetParticipant(participant)) throw slb::Error(db_path + ": no participant '" + participant + "'");
  std::optional<slb::protocol::Protocol> protocol;
  if (p.vm.count("protocol")) {
    protocol = slb::protocol::LoadProtocol(p.vm["protocol"].as<std::string>());
  } else {
    const auto sessions = db.ListSessions(participant);
    if (!sessions.empty()) {
      const auto& last = sessions.back();
      protocol = slb::protocol::ParseProtocol(last.info.protocol_toml,
                                              db_path + " (protocol of session " + std::to_string(last.id) + ")");
    } else {
      protocol = slb::protocol::LoadProtocol(DefaultProtocol());
    }
  }
  const auto progress = slb::protocol::ReadProgress(&db, participant, *protocol);
  if (p.vm.count("json")) {
    nlohmann::json trials = nlohmann::json::array();
    for (const auto& t : progress.trials) {
      nlohmann::json row{{"index", t.plan.index},   {"task", t.plan.task},   {"condition", t.plan.condition},
                         {"repetition", t.plan.repetition}, {"attempt", t.max_attempt}, {"status", "pending"},
                         {"stop_reason", nullptr},  {"duration_s", nullptr}};
      if (t.latest) {
        row["status"] = slb::store::ToString(t.latest->status);
        if (t.latest->stop_reason) row["stop_reason"] = slb::store::ToString(*t.latest->stop_reason);
        if (t.latest->duration_s) row["duration_s"] = *t.latest->duration_s;
      }
      trials.push_back(std::move(row));
    }
    const nlohmann::json out{{"participant", participant},
                             {"protocol", protocol->name},
                             {"total", progress.trials.size()},
                             {"completed", progress.completed},
                             {"skipped", progress.skipped},
                             {"incomplete", progress.incomplete},
                             {"remaining", progress.remaining},
                             {"trials", trials}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("participant %s, protocol %s: %d of %zu completed, %d skipped, %d incomplete, %d remaining\n",
              participant.c_str(), protocol->name.c_str(), progress.completed, progress.trials.size(), progress.skipped,
              progress.incomplete, progress.remaining);
  std::printf("%5s %-12s %-7s %4s %7s %-11s %-15s %s\n", "index", "task", "cond", "rep", "attempt", "status",
              "stop_reason", "duration_s");
  for (const auto& t : progress.trials) {
    std::string status = "pending", reason = "-", duration = "-";
    if (t.latest) {
      status = slb::store::ToString(t.latest->status);
      if (t.latest->stop_reason) reason = slb::store::ToString(*t.latest->stop_reason);
      if (t.latest->duration_s) {
        char text[32];
        std::snprintf(text, sizeof(text), "%.3f", *t.latest->duration_s);
        duration = text;
      }
    }
    std::printf("%5d %-12s %-7s %4d %7d %-11s %-15s %s\n", t.plan.index, t.plan.task.c_str(), t.plan.condition.c_str(),
                t.plan.repetition, t.max_attempt, status.c_str(), reason.c_str(), duration.c_str());
  }
  return 0;
}

int Run(const std::vector<std::string>& args) {
  return slb::cli::RunSubcommands(args, "session", kUsage, {{"run", RunSession}, {"status", Status}});
}

const slb::cli::Registrar kRegistrar({"session", "run (or resume) a study protocol for a participant; show its status", Run});

}  // namespace
