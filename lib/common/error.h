// Error kinds shared by every layer (see STYLE: three kinds of checks).
//  - SLB_DEMAND: an always-on check of an invariant the program relies on (a bug if it fires).
//  - slb::Error: bad user input (a file, a field, an argument); the message says what and where.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace slb {

/// The exit codes of every slbalance program (documented in each program's help and README.md).
inline constexpr int kExitInternal = 1;     // a bug: an exception that is not an slb::Error
inline constexpr int kExitBadInput = 2;     // bad input: an argument, a file, a field, a damaged database
inline constexpr int kExitEnvironment = 3;  // the environment failed: disk full, an I/O error, SIGBUS

/// Bad user input: the message names the file, field or argument and what was expected.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  /// The exit code RunMain makes of it.
  virtual int exit_code() const { return kExitBadInput; }
};

/// Not the input's fault: the disk is full, a device failed. Exit code kExitEnvironment.
class EnvironmentError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return kExitEnvironment; }
};

[[noreturn]] void DemandFailed(const char* condition, const char* file, int line, const char* message);

/// A program's body with the exit every slbalance program makes of what it throws: the message on
/// stderr as "`name`: error: <what>" and the error's exit_code() for slb::Error (2 bad input, 3 the
/// environment), 1 for any other exception; otherwise the body's own exit code.
int RunMain(const std::string& name, const std::function<int()>& body);

}  // namespace slb

/// Always-on invariant check (also in release builds). Not for user input: throw slb::Error there.
#define SLB_DEMAND(condition, message)                                    \
  do {                                                                    \
    if (!(condition)) ::slb::DemandFailed(#condition, __FILE__, __LINE__, message); \
  } while (0)
