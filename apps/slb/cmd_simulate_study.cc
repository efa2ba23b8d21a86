// slb simulate-study: a whole study in the virtual lab. N simulated participants (sim01, sim02,
// ...) with height and mass drawn from the paper's population (lib/sim/population.h), each run
// through the protocol in fast mode by the same SessionRunner as `slb session run --yes`.
//
// Determinism: participant i's anthropometrics come from Rng(DeriveSeed(S, i)), its behaviour
// and trials from the executor seeded with S (the virtual lab mixes in the participant id and
// the trial index), so every participant's results depend on (S, i) only, not on --jobs.
// Concurrency (--jobs J): J worker threads, each with its own executor, Recorder (own SQLite
// connection, WAL) and in-memory marker mirror; the one Database of the file (its writer
// connection) is shared under a mutex. Trial ids interleave across participants when J > 1.
// Re-running with the same arguments resumes: existing sim participants with the same
// anthropometrics are reused and only their remaining trials run.
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <boost/program_options.hpp>

#include "command.h"
#include "common/data_file.h"
#include "common/error.h"
#include "protocol/marker_mirror.h"
#include "protocol/operator_console.h"
#include "protocol/protocol.h"
#include "protocol/session_runner.h"
#include "store/database.h"
#include "store/recorder.h"
#if __has_include("protocol/sim_trial.h")
#include "protocol/sim_trial.h"
#include "sim/population.h"
#include "sim/sim_config.h"
#define SLB_HAVE_SIM_TRIAL 1
#endif

namespace po = boost::program_options;

namespace {

constexpr const char* kUsage =
    "usage: slb simulate-study --participants N --seed S --db FILE [--jobs J] [--protocol FILE]\n"
    "\n"
    "  Creates N simulated participants (sim01 ..; height and mass drawn from the paper's\n"
    "  population, data/sim/lab.toml) in FILE (created if missing) and runs the protocol\n"
    "  (default protocols/balance_study.toml) for each in the virtual lab, as fast as possible,\n"
    "  with J worker threads (default 1). Deterministic for S: each participant's results depend on\n"
    "  S and its index only. Running it again resumes unfinished participants.\n"
    "  Progress on stderr; one line per participant on stdout.\n";

std::uint64_t ParseUnsigned(const std::string& option, const std::string& text, std::uint64_t lo, std::uint64_t hi) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < lo || value > hi) {
    throw slb::Error(option + ": '" + text + "' is not an integer in " + std::to_string(lo) + " .. " + std::to_string(hi));
  }
  return value;
}

#ifdef SLB_HAVE_SIM_TRIAL
// SplitMix64 of S and the participant index: independent streams per participant.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Counts finished trials for the progress bar (stderr, redrawn with \r).
class Progress {
 public:
  Progress(int participants, int trials) : participants_(participants), total_(trials) {}
  void Trial() {
    ++trials_done_;
    Draw();
  }
  void Participant() {
    ++participants_done_;
    Draw();
  }
  void Finish() {
    Draw();
    std::fprintf(stderr, "\n");
  }

 private:
  void Draw() {
    std::lock_guard<std::mutex> lock(mutex_);
    constexpr int kWidth = 30;
    const int done = trials_done_.load();
    const int filled = total_ > 0 ? std::min(kWidth, done * kWidth / total_) : kWidth;
    std::fprintf(stderr, "\r[%s%s] %d/%d trials, %d/%d participants", std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, '.').c_str(), done, total_, participants_done_.load(), participants_);
    std::fflush(stderr);
  }
  int participants_, total_;
  std::atomic<int> trials_done_{0}, participants_done_{0};
  std::mutex mutex_;
};

class StudyConsole : public slb::protocol::AutoOperator {
 public:
  explicit StudyConsole(Progress* progress) : progress_(progress) {}
  void OnTrialFinished(const slb::protocol::TrialPlan&, const slb::protocol::TrialResult& r) override {
    if (r.outcome.reason != slb::store::StopReason::kFault) progress_->Trial();
  }
  void OnSkipped(const slb::protocol::TrialPlan&) override { progress_->Trial(); }

 private:
  Progress* progress_;
};
#endif

int Run(const std::vector<std::string>& args) {
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
  }
  po::options_description desc("slb simulate-study");
  desc.add_options()("participants", po::value<std::string>()->required(), "N")(
      "seed", po::value<std::string>()->required(), "S")("db", po::value<std::string>()->required(), "FILE")(
      "jobs", po::value<std::string>()->default_value("1"), "J")("protocol", po::value<std::string>(), "FILE");
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(desc).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw slb::Error(std::string(e.what()) + " (slb simulate-study --help)");
  }
  const int n = static_cast<int>(ParseUnsigned("--participants", vm["participants"].as<std::string>(), 1, 999));
  const std::uint64_t seed = ParseUnsigned("--seed", vm["seed"].as<std::string>(), 0, UINT64_MAX);
  const int jobs = static_cast<int>(ParseUnsigned("--jobs", vm["jobs"].as<std::string>(), 1, 64));
  const std::string db_path = vm["db"].as<std::string>();
  const std::filesystem::path protocol_path = vm.count("protocol")
                                                  ? std::filesystem::path(vm["protocol"].as<std::string>())
                                                  : slb::ProtocolsDir() / "balance_study.toml";
  const slb::protocol::Protocol protocol = slb::protocol::LoadProtocol(protocol_path);
#ifndef SLB_HAVE_SIM_TRIAL
  (void)n;
  (void)seed;
  (void)jobs;
  (void)db_path;
  throw slb::Error("--lab sim is not available in this build (no virtual-lab executor)");
#else
  const slb::sim::LabConfig lab = slb::sim::LoadLabConfig(slb::DataDir() / "sim" / "lab.toml");
  slb::protocol::SimTrialOptions sim_options;
  sim_options.data_dir = slb::DataDir();
  sim_options.real_time = false;
  sim_options.seed = seed;

  // The participants, drawn before the file is touched.
  const int width = std::max(2, static_cast<int>(std::to_string(n).size()));
  std::vector<slb::store::Participant> participants;
  for (int i = 0; i < n; ++i) {
    slb::sim::Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(i)));
    const slb::sim::ParticipantTraits traits = slb::sim::DrawParticipant(lab.population, &rng);
    std::string number = std::to_string(i + 1);
    if (static_cast<int>(number.size()) < width) number.insert(0, static_cast<std::size_t>(width) - number.size(), '0');
    slb::store::Participant p;
    p.id = "sim" + number;
    p.height_m = std::round(traits.height_m * 1000.0) / 1000.0;  // mm, as a lab would measure
    p.mass_kg = std::round(traits.mass_kg * 10.0) / 10.0;        // 0.1 kg
    slb::store::ValidateParticipant(p);
    participants.push_back(p);
  }

  slb::store::Database db(db_path);
  for (const auto& p : participants) {
    if (const auto existing = db.GetParticipant(p.id)) {
      if (std::abs(existing->height_m - p.height_m) > 1e-9 || std::abs(existing->mass_kg - p.mass_kg) > 1e-9) {
        throw slb::Error(db_path + ": participant " + p.id + " exists with other anthropometrics (another seed?); " +
                         "use a new database");
      }
    } else {
      db.AddParticipant(p);
    }
  }
  // Once, before any worker records (RecoverInterruptedTrials touches every session).
  const int recovered = db.RecoverInterruptedTrials();
  if (recovered > 0) std::fprintf(stderr, "%d interrupted trial(s) marked incomplete\n", recovered);

  const int per_participant = static_cast<int>(slb::protocol::ExpandTrials(protocol).size());
  Progress progress(n, n * per_participant);
  std::mutex db_mutex;
  std::atomic<int> next{0};
  std::vector<slb::protocol::RunSummary> summaries(static_cast<std::size_t>(n));
  std::vector<std::string> errors(static_cast<std::size_t>(jobs));
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&](int w) {
    try {
      slb::protocol::SimTrialExecutor executor(sim_options);
      std::unique_ptr<slb::store::Database> mirror;
      std::unique_ptr<slb::store::Recorder> recorder;
      {
        std::lock_guard<std::mutex> lock(db_mutex);
        std::vector<std::string> names;
        for (const auto& m : executor.resources().markers.markers) names.push_back(m.name);
        mirror = slb::protocol::MirrorMarkers(&db, names);
        recorder = std::make_unique<slb::store::Recorder>(&db);
      }
      StudyConsole console(&progress);
      slb::protocol::RunnerOptions options;
      options.real_time = false;
      options.seed = static_cast<std::int64_t>(seed);
      options.db_mutex = &db_mutex;
      options.executor_database = mirror.get();
      options.recover_interrupted = false;
      slb::protocol::SessionRunner runner(&db, recorder.get(), &executor, &console, options);
      for (int i = next++; i < n; i = next++) {
        summaries[static_cast<std::size_t>(i)] = runner.Run(protocol, participants[static_cast<std::size_t>(i)].id);
        progress.Participant();
      }
      recorder->Close();
    } catch (const std::exception& e) {
      errors[static_cast<std::size_t>(w)] = e.what();
      next = n;  // stop the other workers after their current participant
    }
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < jobs; ++w) threads.emplace_back(worker, w);
  for (auto& t : threads) t.join();
  progress.Finish();
  for (const auto& e : errors) {
    if (!e.empty()) throw slb::Error("simulate-study: " + e);
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int remaining = 0;
  for (int i = 0; i < n; ++i) {
    const auto& p = participants[static_cast<std::size_t>(i)];
    const auto& s = summaries[static_cast<std::size_t>(i)];
    std::printf("%s height %.3f m mass %.1f kg: %d trial(s) run, %d completed, %d faulted, %d remaining\n", p.id.c_str(),
                p.height_m, p.mass_kg, s.trials_run, s.completed, s.faults, s.remaining);
    remaining += s.remaining;
  }
  std::printf("%d participant(s), protocol %s, %s: %.1f s wall time with %d job(s)\n", n, protocol.name.c_str(),
              db_path.c_str(), wall_s, jobs);
  return remaining == 0 ? 0 : 1;
#endif
}

const slb::cli::Registrar kRegistrar({"simulate-study", "run a whole study with simulated participants in the virtual lab", Run});

}  // namespace
