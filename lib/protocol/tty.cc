#include "protocol/tty.h"

#include <signal.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <exception>

namespace slb::protocol {
namespace {

std::atomic<bool> g_resized{false};
void OnResize(int) { g_resized.store(true); }

// What the one terminal mode (the screen's, or line mode's echo off) changed, for the restore at
// exit (atexit, std::terminate).
struct Saved {
  bool active{false};
  bool screen{false};  // the alternate screen was entered on out_fd
  int in_fd{-1};
  int out_fd{-1};
  termios modes{};
};
Saved g_saved;
std::terminate_handler g_previous_terminate = nullptr;

void Restore() {
  if (!g_saved.active) return;
  g_saved.active = false;
  if (g_saved.screen) {
    static const char kLeave[] = "\033[0m\033[?25h\033[?1049l";  // colours off, cursor shown, normal screen
    [[maybe_unused]] const ssize_t n = ::write(g_saved.out_fd, kLeave, sizeof(kLeave) - 1);
  }
  ::tcsetattr(g_saved.in_fd, TCSADRAIN, &g_saved.modes);
}

void RestoreAndTerminate() {
  Restore();
  if (g_previous_terminate != nullptr) g_previous_terminate();
  std::abort();
}

// Saves in_fd's modes for Restore (registered once with atexit and std::terminate) and turns
// `off` (local mode flags) off; false when in_fd is not a terminal or another mode is held.
bool Change(int in_fd, int out_fd, tcflag_t off, bool screen) {
  static const bool registered = [] {
    std::atexit(Restore);
    g_previous_terminate = std::set_terminate(RestoreAndTerminate);
    return true;
  }();
  (void)registered;
  if (g_saved.active) return false;
  termios modes{};
  if (::tcgetattr(in_fd, &modes) != 0) return false;
  g_saved = Saved{true, screen, in_fd, out_fd, modes};
  termios changed = modes;
  changed.c_lflag &= ~off;
  if ((off & ICANON) != 0) {  // keys read one by one
    changed.c_cc[VMIN] = 1;
    changed.c_cc[VTIME] = 0;
  }
  ::tcsetattr(in_fd, TCSADRAIN, &changed);
  return true;
}

}  // namespace

bool TerminalSize(int fd, int* cols, int* rows) {
  winsize w{};
  if (::ioctl(fd, TIOCGWINSZ, &w) != 0 || w.ws_col == 0 || w.ws_row == 0) return false;
  *cols = w.ws_col;
  *rows = w.ws_row;
  return true;
}

void WatchResize() {
  static const bool installed = [] {
    struct sigaction sa {};
    sa.sa_handler = OnResize;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGWINCH, &sa, nullptr);
    return true;
  }();
  (void)installed;
}

bool TakeResize() { return g_resized.exchange(false); }

void ScreenMode::Enter(int in_fd, std::FILE* out) {
  if (entered_) return;
  // Keys read one by one, never echoed.
  if (!Change(in_fd, ::fileno(out), static_cast<tcflag_t>(ICANON | ECHO), /*screen=*/true)) return;
  std::fflush(out);
  std::fputs("\033[?1049h\033[H\033[2J", out);  // the alternate screen, cleared
  std::fflush(out);
  out_ = out;
  entered_ = true;
}

void ScreenMode::Leave() {
  if (!entered_) return;
  entered_ = false;
  std::fflush(out_);
  Restore();
}

void EchoOff::Enter(int in_fd) {
  if (entered_) return;
  // Line editing kept (Enter still ends a line, tcflush still discards), nothing echoed, not even
  // the newline (ECHONL).
  entered_ = Change(in_fd, -1, static_cast<tcflag_t>(ECHO | ECHONL), /*screen=*/false);
}

void EchoOff::Leave() {
  if (!entered_) return;
  entered_ = false;
  Restore();
}

}  // namespace slb::protocol
