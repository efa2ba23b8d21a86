// slb simulate-study: a whole study in the virtual lab (lib/studies/study_runner.h), a sweep of
// studies over the unvalidated parameters (lib/studies/study_sweep.h), or the merge of a sweep's
// shards.
#include <cstdio>
#include <fstream>

#include "command.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/file_write.h"
#include "common/options.h"
#include "protocol/protocol.h"
#include "studies/study_runner.h"
#include "studies/study_sweep.h"

namespace slb::cli {
namespace {

nlohmann::json ReadJson(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(file + ": not JSON (" + std::string(e.what()) + ")");
  }
}

int Run(const std::vector<std::string>& args) {
  studies::StudyRequest r;
  std::string protocol_file, vary, shard = "1/1", out_file;
  int draws = 10;
  bool merge = false, keep = false;
  std::vector<std::string> merge_files;
  Options o("slb simulate-study",
            "--participants N --seed S --db FILE [--jobs J] [--protocol FILE]\n"
            "       slb simulate-study --participants N --seed S --vary P=LO:HI[,...] [--draws D] --db DIR --out FILE\n"
            "                          [--shard K/N] [--jobs J] [--keep-dbs]\n"
            "       slb simulate-study --merge SHARD.json... --out FILE",
            "Creates N simulated participants (sim01 ..; height and mass drawn from the paper's population,\n"
            "data/sim/lab.toml) in FILE (created if missing) and runs the protocol for each in the virtual lab,\n"
            "as fast as possible. Deterministic for S: each participant's results depend on S and its index only.\n"
            "Running it again resumes unfinished participants. Progress on stderr; one line per participant.\n"
            "\n"
            "With --vary: a posterior predictive check. D studies of N participants, each with the listed\n"
            "parameters drawn uniformly in [LO, HI] (P = human.<key> of data/sim/human.toml or lab.<key> of\n"
            "data/sim/lab.toml, in that file's units), each analysed as `slb report` does; FILE (JSON) counts how\n"
            "often each ordering of the conditions and each significant effect comes out, and the table is\n"
            "printed. DIR holds the draws' databases while they run. --shard K/N runs every N-th draw (a batch\n"
            "array); --merge joins the shards' files into exactly the unsharded result.");
  o.Value("participants", &r.participants, "N", "simulated participants (per study)").Range(1, 999)
      .Value("seed", &r.seed, "S", "study (or sweep) seed")
      .Value("db", &r.db_path, "FILE", "study database (created if missing); with --vary a directory")
      .Value("jobs", &r.jobs, "J", "worker threads").Range(1, 64)
      .Value("protocol", &protocol_file, "FILE", "protocol file (default protocols/balance_study.toml)")
      .Value("vary", &vary, "P=LO:HI,...", "parameters to sweep and their ranges")
      .Value("draws", &draws, "D", "studies in the sweep").Range(1, 10000)
      .Value("shard", &shard, "K/N", "run the draws d with d mod N = K - 1")
      .Value("out", &out_file, "FILE", "the sweep's (or merge's) result, JSON")
      .Flag("keep-dbs", &keep, "keep every draw's study database in DIR")
      .Flag("merge", &merge, "merge the shard results given as files")
      .Positional("SHARD.json", &merge_files, "shard results (with --merge)");
  if (!o.Parse(args)) return 0;
  if (merge) {
    if (merge_files.empty() || out_file.empty()) throw Error("--merge: expected shard files and --out FILE");
    std::vector<studies::SweepResult> parts;
    for (const auto& f : merge_files) parts.push_back(studies::SweepResult::FromJson(ReadJson(f), f));
    const studies::SweepResult merged = studies::MergeSweeps(parts);
    WriteJsonFile(out_file, merged.ToJson());
    std::printf("%s", studies::SummaryTable(merged).c_str());
    return merged.summary.complete ? 0 : 1;
  }
  if (!merge_files.empty()) throw Error("unexpected argument '" + merge_files.front() + "' (files only with --merge)");
  for (const char* name : {"participants", "seed", "db"}) {
    if (!o.Given(name)) throw Error(std::string("--") + name + " is required");
  }
  r.protocol_path = protocol_file;
  if (!vary.empty()) {
    if (out_file.empty()) throw Error("--vary: --out FILE is required");
    studies::SweepRequest s;
    s.participants = r.participants;
    s.jobs = r.jobs;
    s.seed = r.seed;
    s.draws = draws;
    s.vary = studies::ParseVary(vary);
    s.shard = studies::ParseShard(shard);
    s.work_dir = r.db_path;
    s.keep_databases = keep;
    s.protocol_path = protocol_file;
    const studies::SweepResult result = studies::RunSweep(s, [](const studies::SweepDraw& d) {
      std::fprintf(stderr, "draw %d done\n", d.index);
    });
    WriteJsonFile(out_file, result.ToJson());
    std::printf("%s", studies::SummaryTable(result).c_str());
    return 0;
  }
  if (o.Given("shard") || o.Given("draws") || o.Given("out") || keep) {
    throw Error("--shard, --draws, --out and --keep-dbs go with --vary");
  }
  const protocol::Protocol p = protocol::LoadProtocol(protocol_file.empty() ? ProtocolsDir() / "balance_study.toml"
                                                                             : std::filesystem::path(protocol_file));
  studies::ProgressBar bar(r.participants * static_cast<int>(protocol::ExpandTrials(p).size()), r.participants);
  const studies::StudyResult s = studies::RunSimulatedStudy(r, &bar);
  if (s.recovered > 0) std::fprintf(stderr, "%d interrupted trial(s) marked incomplete\n", s.recovered);
  for (const auto& row : s.rows) {
    std::printf("%s height %.3f m mass %.1f kg: %d trial(s) run, %d completed, %d faulted, %d remaining\n",
                row.participant.id.c_str(), row.participant.height_m, row.participant.mass_kg, row.summary.trials_run,
                row.summary.completed, row.summary.faults, row.summary.remaining);
  }
  std::printf("%zu participant(s), protocol %s, %s: %.1f s wall time with %d job(s)\n", s.rows.size(),
              s.protocol_name.c_str(), r.db_path.c_str(), s.wall_s, r.jobs);
  return s.remaining == 0 ? 0 : 1;
}

const Registrar kRegistrar({"simulate-study", "run a whole study with simulated participants in the virtual lab", Run});

}  // namespace
}  // namespace slb::cli
