// The terminal under the experimenter's console: its size, the SIGWINCH flag, the screen mode (the
// alternate screen, echo and line editing off) and line mode's echo off during a trial (keys typed
// then never show in the live line), each with ISIG kept, so Ctrl-C is still SIGINT for
// common/realtime's handlers, and the terminal restored on every way out: Leave, the destructor,
// std::exit / return from main (atexit) and std::terminate (an uncaught exception). One of the two
// modes at a time (the second is not entered while the first is held).
#pragma once

#include <cstdio>

namespace slb::protocol {

/// The size of the terminal on `fd`; false when it is not a terminal or says nothing.
bool TerminalSize(int fd, int* cols, int* rows);

/// Installs (once) the SIGWINCH handler; TakeResize() is true once after each resize.
void WatchResize();
bool TakeResize();

class ScreenMode {
 public:
  ScreenMode() = default;
  ScreenMode(const ScreenMode&) = delete;
  ScreenMode& operator=(const ScreenMode&) = delete;
  ~ScreenMode() { Leave(); }
  /// The alternate screen on `out`, echo and canonical input off on `in_fd` (a terminal).
  void Enter(int in_fd, std::FILE* out);
  /// Back to the normal screen and the terminal's saved modes; nothing when not entered.
  void Leave();
  bool entered() const { return entered_; }

 private:
  bool entered_{false};
  std::FILE* out_{nullptr};
};

/// Line mode's echo off: echo (and the newline's echo) off on a terminal, line editing kept.
class EchoOff {
 public:
  EchoOff() = default;
  EchoOff(const EchoOff&) = delete;
  EchoOff& operator=(const EchoOff&) = delete;
  ~EchoOff() { Leave(); }
  /// Echo off on `in_fd`; nothing when it is not a terminal or the screen mode is held.
  void Enter(int in_fd);
  /// The terminal's saved modes back; nothing when not entered.
  void Leave();
  bool entered() const { return entered_; }

 private:
  bool entered_{false};
};

}  // namespace slb::protocol
