// slb session run|status: run (or resume) a study protocol for one participant, and show where a
// participant stands (lib/protocol/session_commands.h; the rules: lib/protocol/README.md).
#include <cstdio>

#include "command.h"
#include "comm/bus_options.h"
#include "common/options.h"
#include "protocol/session_commands.h"

namespace slb::cli {
namespace {

constexpr const char* kUsage =
    "usage: slb session run    --db FILE --participant ID [--protocol FILE] [--lab sim|lcm] [--lcm-url URL]\n"
    "                          [--lab-key FILE | --insecure-no-lab-key] [--fast] [--yes] [--seed S]\n"
    "                          [--line-mode]\n"
    "       slb session status --db FILE --participant ID [--protocol FILE] [--json]\n"
    "  (slb session run --help, slb session status --help)\n";

int RunCommand(const std::vector<std::string>& args) {
  protocol::SessionRunRequest r;
  std::string protocol_file;
  comm::BusOptions bus;
  Options o("slb session run", "--db FILE --participant ID [options]",
            "Runs the protocol's trials for the participant, resuming at the first trial that is not done\n"
            "(completed or skipped) in any earlier session of this protocol. Before each trial: Enter = start,\n"
            "r = redo the previous trial (the earlier attempt is superseded), s = skip (stored as skipped),\n"
            "n = leave it for a later run, q = quit (resume later with the same command); skip and redo ask\n"
            "to confirm (y, or y and a note, stored as an event). Keys typed before a prompt are discarded.\n"
            "Ctrl-C aborts the running trial (the belt stops), cancels the countdown, ends the rest, and at a\n"
            "prompt quits; SIGTERM and SIGHUP end the run. The session is closed in every case.\n"
            "Exit 0 when the protocol is done or the operator quit, 1 when trials remain after faults,\n"
            "2 for bad input (the database is left unchanged), 128 + N after signal N (SIGTERM, SIGHUP).");
  o.Value("db", &r.db_path, "FILE", "study database")
      .Required()
      .Value("participant", &r.participant, "ID", "participant id")
      .Required()
      .Printable()
      .Value("protocol", &protocol_file, "FILE", "protocol file (default protocols/balance_study.toml)")
      .Choice(
          "lab", &r.lab, lab::kLabKinds, lab::LabKindName,
          "sim: the virtual lab in this process; lcm: the lab's processes over LCM (slb-lab --session and "
          "slb-controller --session, or the real lab's bridges); this process records every stream");
  comm::AddBusOptions(o, &bus, comm::BusRole::kRunner);  // --lab lcm only
  o.Flag("line-mode", &r.line_mode,
            "one line per event even on a terminal of 80 columns or more (the fixed screen is shown on a "
            "terminal of at least 80 x 24; line mode below that and off a terminal)")
      .Flag("fast", &r.fast, "do not pace the virtual lab, the countdown and the rest at real time")
      .Flag(
          "yes", &r.yes,
          "no questions, for the virtual lab only (refused with --lab lcm): start every trial; after a fault "
          "retry once, then go on")
      .Value("seed", &r.seed, "S", "random seed of the virtual lab, stored with the session");
  if (!o.Parse(args)) return 0;
  r.protocol_path = protocol_file;
  r.lcm_url = bus.lcm_url;
  r.allow_lcm_ttl = bus.allow_lcm_ttl;
  r.lab_key = bus.lab_key;
  const protocol::RunSummary s = protocol::RunSession(r, [](const std::string& line) { std::printf("%s\n", line.c_str()); });
  std::printf("\n%s\n", protocol::SummaryLine(s).c_str());
  return protocol::ExitCode(s);
}

int StatusCommand(const std::vector<std::string>& args) {
  protocol::SessionStatusRequest r;
  std::string protocol_file;
  bool json = false;
  Options o("slb session status", "--db FILE --participant ID [--protocol FILE] [--json]",
            "One line per protocol trial with its latest attempt; remaining = total - completed - skipped, and\n"
            "incomplete counts the trials not done that were attempted.");
  o.Value("db", &r.db_path, "FILE", "study database").Required()
      .Value("participant", &r.participant, "ID", "participant id").Required().Printable()
      .Value("protocol", &protocol_file, "FILE",
             "protocol file (default: the protocol stored with the participant's latest session, else "
             "protocols/balance_study.toml)")
      .Flag("json", &json, "one JSON object {participant, protocol, total, completed, skipped, incomplete, remaining, trials}");
  if (!o.Parse(args)) return 0;
  r.protocol_path = protocol_file;
  const protocol::SessionStatusReport status = protocol::SessionStatus(r);
  if (json) {
    std::printf("%s\n", status.ToJson().dump(2).c_str());
  } else {
    std::fputs(protocol::SessionStatusText(status).c_str(), stdout);
  }
  return status.damaged > 0 ? 2 : 0;  // a trial whose data do not verify (listed above)
}

int Run(const std::vector<std::string>& args) {
  return RunSubcommands(args, "session", kUsage, {{"run", RunCommand}, {"status", StatusCommand}});
}

const Registrar kRegistrar({"session", "run (or resume) a study protocol for a participant; show its status", Run});

}  // namespace
}  // namespace slb::cli
