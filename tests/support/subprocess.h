// Running the built binaries from tests: a command line with its output captured, a process
// started in the background with its stdout in a file, its exit and the JSON summary it printed.
// Shared by the CLI and multi-process tests.
#pragma once

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/test_files.h"

namespace slb::testing {

struct CommandResult {
  int exit_code{-1};
  std::string out;  // stdout and stderr together
};

/// Runs `command_line` through the shell with stderr folded into stdout.
inline CommandResult RunCommand(const std::string& command_line) {
  CommandResult r;
  FILE* pipe = ::popen((command_line + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) r.out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// A command line with `enters` lines of Enter on its standard input: the experimenter's answers
/// to `slb session run --lab lcm` (which refuses --yes: a real lab is never unattended), one
/// trial started per Enter; at the end of the input the session quits.
inline std::string Answering(int enters, const std::string& command_line) {
  std::string lines;
  for (int i = 0; i < enters; ++i) lines += "\\n";
  return "printf '" + lines + "' | " + command_line;
}

/// Starts argv[0] with `argv` in a child process whose stdout goes to `out_file` (and whose stdin
/// is `in_file` when one is given).
inline pid_t Spawn(const std::vector<std::string>& argv, const std::string& out_file,
                   const std::string& in_file = "") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(out_file.c_str(), "w", stdout);
    if (!in_file.empty()) std::freopen(in_file.c_str(), "r", stdin);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for `pid` to end; true when it exited by itself with status 0.
inline bool WaitSucceeded(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

/// The JSON summary a process printed into `out_file` (`--summary-json`, printed last): the last
/// JSON object that starts a line (log lines may come before it), else the whole file; a
/// discarded value (is_discarded()) when that is not JSON.
inline nlohmann::json ReadSummaryJson(const std::string& out_file) {
  const std::string text = testutil::ReadBytes(out_file);
  const std::size_t brace = text.rfind("\n{");
  return nlohmann::json::parse(brace == std::string::npos ? text : text.substr(brace + 1), nullptr, false);
}

}  // namespace slb::testing
