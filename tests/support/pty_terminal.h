// A program on a pseudo-terminal, as an experimenter's terminal runs it (forkpty): its size set
// (TIOCSWINSZ, and changed later as a window is resized: the kernel sends SIGWINCH), keys typed
// (Ctrl-C through the line discipline), everything it wrote kept, its exit code.
#pragma once

#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace slb::testing {

class PtyTerminal {
 public:
  PtyTerminal(const std::vector<std::string>& argv, int cols, int rows) {
    winsize size{};
    size.ws_col = static_cast<unsigned short>(cols);
    size.ws_row = static_cast<unsigned short>(rows);
    pid_ = ::forkpty(&master_, nullptr, nullptr, &size);
    if (pid_ == 0) {
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  ~PtyTerminal() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (master_ >= 0) ::close(master_);
  }
  PtyTerminal(const PtyTerminal&) = delete;
  PtyTerminal& operator=(const PtyTerminal&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  /// A window resize: the new size, and SIGWINCH to the program (the kernel sends it).
  void Resize(int cols, int rows) {
    winsize size{};
    size.ws_col = static_cast<unsigned short>(cols);
    size.ws_row = static_cast<unsigned short>(rows);
    ::ioctl(master_, TIOCSWINSZ, &size);
  }
  /// The terminal's modes as the program left them (Linux: the master reports the slave's).
  termios Modes() const {
    termios t{};
    ::tcgetattr(master_, &t);
    return t;
  }

  /// Reads until `done()` is true (checked after every read) or `timeout_s`; false on timeout or
  /// when the program closed the terminal first without `done()`.
  bool WaitUntil(const std::function<bool()>& done, double timeout_s = 10.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!done()) {
      if (std::chrono::steady_clock::now() > end) return false;
      if (!Pump(50)) return done();
    }
    return true;
  }
  /// Reads until `text` appears in the output after `from` (a position in output()).
  bool WaitFor(const std::string& text, double timeout_s = 10.0, std::size_t from = 0) {
    return WaitUntil([&] { return out_.find(text, from) != std::string::npos; }, timeout_s);
  }
  /// Reads for `seconds`, whatever comes.
  void Drain(double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end && Pump(50)) {
    }
  }
  bool Type(const std::string& keys) {
    return ::write(master_, keys.data(), keys.size()) == static_cast<ssize_t>(keys.size());
  }
  /// Waits for the program to exit; its exit code (128 + signal when killed), -1 on timeout.
  int Exit(double timeout_s = 10.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      Pump(20);
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        Drain(0.1);
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
    }
    return -1;
  }
  /// Everything the program wrote so far.
  const std::string& output() const { return out_; }
  /// Called with each chunk as it is read (a terminal emulator).
  void OnOutput(std::function<void(const std::string&)> sink) { sink_ = std::move(sink); }

 private:
  // False at end of output (the program closed the terminal).
  bool Pump(int timeout_ms) {
    pollfd p{master_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return true;
    char buffer[4096];
    const ssize_t n = ::read(master_, buffer, sizeof(buffer));
    if (n <= 0) return false;
    const std::string chunk(buffer, static_cast<std::size_t>(n));
    out_ += chunk;
    if (sink_) sink_(chunk);
    return true;
  }
  int master_{-1};
  pid_t pid_{-1};
  bool exited_{false};
  std::string out_;
  std::function<void(const std::string&)> sink_;
};

}  // namespace slb::testing
