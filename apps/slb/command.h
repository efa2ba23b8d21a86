// The `slb` CLI: one binary, one sub-command per file (cmd_<name>.cc), each registering itself.
// A command parses its arguments, calls the libraries and prints; it holds no logic of its own.
// Errors: throw slb::Error (bad input, exit 2 with the message) or return a non-zero exit code.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace slb::cli {

struct Command {
  std::string name;     // "stats", "session", "bench", ...
  std::string summary;  // one line for `slb --help`
  // args excludes "slb" and the command name.
  std::function<int(const std::vector<std::string>& args)> run;
};

/// Registers a command at static-initialisation time; use one `static const Registrar` per file.
struct Registrar {
  explicit Registrar(Command command);
};

const std::vector<Command>& Commands();

/// --leave-out-damaged, the one flag of every reader of many trials (report, export csv, export bids).
inline constexpr const char* kLeaveOutDamagedFlag = "leave-out-damaged";
inline constexpr const char* kLeaveOutDamagedHelp =
    "a trial whose data do not verify (slb store verify) is left out and listed (default: refused, exit 2)";

/// Splits `args` into a sub-command word and the rest (for two-level commands like
/// `slb stats friedman FILE`); prints `usage` and returns false when args is empty or asks for help.
bool SplitSubcommand(const std::vector<std::string>& args, std::string* sub, std::vector<std::string>* rest);

struct Subcommand {
  const char* name;
  std::function<int(const std::vector<std::string>& args)> run;
};

/// Two-level dispatch (`slb <command> <sub> ...`): prints `usage` for no arguments (on stderr,
/// exit 2) or for `slb <command> --help` (stdout, exit 0), runs the matching sub-command (which
/// answers its own --help), and throws slb::Error naming `command` and the expected words for an
/// unknown one.
int RunSubcommands(const std::vector<std::string>& args, const char* command, const char* usage,
                   const std::vector<Subcommand>& subs);

}  // namespace slb::cli
