// The terminal under the fixed screen: its size, the SIGWINCH flag, and the screen mode (the
// alternate screen, echo and line editing off; ISIG kept, so Ctrl-C is still SIGINT for
// common/realtime's handlers) with the terminal restored on every way out: Leave, the
// destructor, std::exit / return from main (atexit) and std::terminate (an uncaught exception).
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

}  // namespace slb::protocol
