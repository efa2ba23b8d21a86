// slb store verify|recover: a study file checked trial by trial against its stream digests, and the
// trials that verify copied out of a damaged one (lib/store/integrity.h).
#include <cstdio>

#include <nlohmann/json.hpp>

#include "command.h"
#include "common/options.h"
#include "store/integrity.h"
#include "store/samples.h"

namespace slb::cli {
namespace {

constexpr const char* kUsage =
    "usage: slb store verify  --db FILE [--full] [--json]\n"
    "       slb store recover --db BAD --out NEW\n\n"
    "  verify   reads every trial and checks each stream against the digest committed when the trial\n"
    "           ended (row count + XXH3-64 of the rows); --full adds SQLite's PRAGMA integrity_check.\n"
    "           Exit 0: every trial whole; 2: a trial (or, with --full, the file) is damaged.\n"
    "  recover  copies into the new file NEW every trial of BAD whose digests verify (with participants,\n"
    "           sessions, markers, events); lists the trials left behind. Analyses are not copied.\n";

nlohmann::json ProblemsJson(const std::vector<store::DamagedTrial>& trials) {
  nlohmann::json out = nlohmann::json::array();
  for (const store::DamagedTrial& t : trials) {
    for (const store::StreamProblem& p : t.problems) {
      out.push_back({{"trial_id", t.trial_id}, {"stream", store::StreamTable(p.stream)}, {"problem", p.message}});
    }
  }
  return out;
}

void PrintProblems(const std::vector<store::DamagedTrial>& trials) {
  for (const store::DamagedTrial& t : trials) {
    for (const store::StreamProblem& p : t.problems) std::printf("  trial %lld: %s\n", static_cast<long long>(t.trial_id), p.message.c_str());
  }
}

int Verify(const std::vector<std::string>& args) {
  std::string db;
  bool full = false, json = false;
  Options o("slb store verify", "--db FILE [--full] [--json]",
            "Checks every trial's streams against their committed digests; --full adds PRAGMA integrity_check.\n"
            "Exit 0 when the file is whole, 2 when a trial (or the file) is damaged.");
  o.Value("db", &db, "FILE", "study database").Required()
      .Flag("full", &full, "also PRAGMA integrity_check (every index against its table; slower)")
      .Flag("json", &json, "one JSON object {db, schema_version, trials, verified, unverifiable, damaged, integrity_check}");
  if (!o.Parse(args)) return 0;
  const store::StoreVerification v = store::VerifyStore(db, full);
  if (json) {
    nlohmann::json out{{"db", v.path},           {"schema_version", v.schema_version}, {"trials", v.trials},
                       {"verified", v.verified}, {"unverifiable", v.unverifiable},     {"damaged", ProblemsJson(v.damaged)},
                       {"integrity_check", nullptr}, {"whole", v.whole()}};
    if (full) out["integrity_check"] = v.integrity_check;
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("%s: %d trials: %d verified, %d without a digest (running, or schema version < 3), %zu damaged\n",
                v.path.c_str(), v.trials, v.verified, v.unverifiable, v.damaged.size());
    PrintProblems(v.damaged);
    if (full) {
      std::printf("PRAGMA integrity_check: %s\n", v.integrity_check.size() == 1 ? v.integrity_check[0].c_str() : "");
      if (v.integrity_check.size() != 1) {
        for (const std::string& line : v.integrity_check) std::printf("  %s\n", line.c_str());
      }
    }
    if (!v.whole()) std::printf("not whole: `slb store recover --db %s --out NEW` copies the trials that verify\n", v.path.c_str());
  }
  return v.whole() ? 0 : 2;
}

int Recover(const std::vector<std::string>& args) {
  std::string from, to;
  Options o("slb store recover", "--db BAD --out NEW",
            "Copies every trial of BAD whose digests verify, with participants, sessions, markers and events,\n"
            "into the new database NEW under the same ids, and lists the trials left behind.");
  o.Value("db", &from, "BAD", "damaged study database (read only)").Required()
      .Value("out", &to, "NEW", "new database (must not exist)").Required();
  if (!o.Parse(args)) return 0;
  const store::StoreRecovery r = store::RecoverStore(from, to);
  std::printf("%s: %zu trials copied into %s (%d participants, %d sessions, %d events); %zu left behind\n", from.c_str(),
              r.copied.size(), to.c_str(), r.participants, r.sessions, r.events, r.left.size());
  PrintProblems(r.left);
  return 0;
}

int Run(const std::vector<std::string>& args) {
  return RunSubcommands(args, "store", kUsage, {{"verify", Verify}, {"recover", Recover}});
}

const Registrar kRegistrar({"store", "verify a study database's trials by their digests, or recover the sound ones", Run});

}  // namespace
}  // namespace slb::cli
