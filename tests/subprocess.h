// Running the built binaries from tests: a command line with its output captured, and a process
// started in the background with its stdout in a file. Shared by the CLI and multi-process tests.
#pragma once

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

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

/// Starts argv[0] with `argv` in a child process whose stdout goes to `out_file`.
inline pid_t Spawn(const std::vector<std::string>& argv, const std::string& out_file) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(out_file.c_str(), "w", stdout);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace slb::testing
