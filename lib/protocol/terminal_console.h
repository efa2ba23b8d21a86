// The experimenter's terminal during `slb session run`: the prompt before each trial (Enter =
// start, r = redo, s = skip, n = later, q = quit; skip and redo are confirmed and may carry a
// note), a banner when the equipment changes, the countdown, a live status line with the elapsed
// time against the limit, the rest between trials as a countdown, and each trial's result.
//
// Keys typed ahead (during a trial, a countdown or a rest) are discarded before every prompt on a
// terminal (tcflush), so a stray Enter can never start the next trial and the belt. An interrupt
// (Ctrl-C: the flag given, set by common/realtime's stop handlers) at a prompt means q.
//
// Two ways of showing it, the same words in both:
//   - the fixed screen (screen.h), when stdin and stdout are a terminal of at least 80 columns:
//     the alternate screen redrawn in place at about 10 Hz (at the prompt, and with each live
//     update), nothing echoed but what is typed at the prompt (shown on the prompt row), the
//     terminal restored on every way out (tty.h). A resize (SIGWINCH) redraws it, and below 80
//     columns switches to line mode (and back at 80 or more);
//   - line mode, everywhere else: one line per event; the live line, countdown and rest redrawn
//     in place (\r, erase to end of line, clipped to the terminal's width so it never wraps) only
//     on a terminal, where keys typed from the countdown to the next prompt are not echoed (tty.h
//     EchoOff, restored like the screen); off a terminal (a log file, a pipe) the live line is left out and the
//     countdown and rest are one line each.
// On leaving the screen the messages it showed are printed on the normal screen, so the log of
// the run stays in the terminal's history.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "protocol/operator_console.h"
#include "protocol/protocol.h"
#include "protocol/screen.h"
#include "protocol/tty.h"

namespace slb::protocol {

class TerminalConsole : public OperatorConsole {
 public:
  /// `ask`: false for --yes (every trial starts, a fault is retried once). `interrupt`: the flag
  /// Ctrl-C sets (null: none). `in_fd`/`out`: the terminal (stdin, stdout).
  /// `line_mode`: never the fixed screen (slb session run --line-mode).
  TerminalConsole(const Protocol& protocol, bool ask, const std::atomic<bool>* interrupt = nullptr,
                  int in_fd = 0, std::FILE* out = stdout, bool line_mode = false);
  ~TerminalConsole() override;
  /// "participant P01, lab lcm": the screen's heading names what runs (line mode: not shown).
  void SetTitle(const std::string& title);
  /// True while the fixed screen is shown.
  bool screen() const { return screen_mode_.entered(); }
  OperatorAction Decide(const OperatorPrompt& p) override;
  std::string TakeNote() override;
  void OnCountdown(const lab::TrialPlan& plan, int left) override;
  void OnRest(const lab::TrialPlan* next, int left) override;
  bool RestEndRequested() override;
  void OnTrialStarted(const lab::TrialPlan& plan, std::int64_t trial_id, int attempt) override;
  void OnLive(const lab::LiveStatus& s) override;
  void OnTrialFinished(const lab::TrialPlan& plan, const TrialResult& r) override;
  void OnSkipped(const lab::TrialPlan& plan) override;
  void OnNotStarted(const lab::TrialPlan& plan, const std::string& missing) override;
  void OnMessage(const std::string& text) override;

  /// "frontal_bow / NoComp / repetition 2 of 5" in the protocol's names.
  std::string Describe(const lab::TrialPlan& plan) const;
  /// "NoComp: backpack on, arms held still" ("Passive (NoComp): ..." for a protocol's own name).
  std::string Banner(model::Condition c) const;

 private:
  enum class Read { kLine, kEnd, kInterrupted };
  Read ReadLine(std::string* line);
  void DiscardTypeAhead();
  /// Asks `question`; "y" (optionally followed by a note) confirms. Interrupt or end of input: no.
  bool Confirm(const std::string& question, bool* quit);
  /// After the last trial: redo the last one, or finish.
  OperatorAction DecideAfterLast(const OperatorPrompt& p);
  /// The equipment banner when it changes, the trial's line and why it is offered again.
  void ShowTrial(const OperatorPrompt& p);
  /// Enter / s / r / n / q about the shown trial, skip and redo confirmed.
  OperatorAction AskAboutTrial(const OperatorPrompt& p);
  /// "r = redo trial 3 (...) as attempt 2"; empty when there is nothing to redo.
  std::string RedoOffer(const OperatorPrompt& p) const;
  void Status(const std::string& text);  // a line redrawn in place (terminal only); the screen's detail row
  void EndStatus();                      // ends a status line before other output
  bool Interrupted() const { return interrupt_ != nullptr && interrupt_->load(); }
  /// Text as line mode prints it ("\n", "  " indents): printed, or its lines added to the screen's messages.
  void Print(const std::string& text);
  /// A question ("  Enter = start ...\n  > "): printed, or shown on the screen's prompt rows.
  void Ask(const std::string& text);
  /// Screen or line mode for the terminal's size now; redraws the screen (at most every 100 ms
  /// unless `force`).
  void Refresh(bool force = false);
  void Draw();  // the screen's frame, now (mutex_ held)
  void EnterScreen();
  void LeaveScreen();
  /// Line mode, stdin a terminal: echo off (`on`) from the countdown to the next prompt, so keys
  /// typed during the countdown, the trial and the rest never show in the live line (they are
  /// discarded before the prompt anyway); back on (`!on`) for the prompt's answer.
  void Quiet(bool on);
  void UpdateTrials(const OperatorPrompt& p);

  const Protocol& protocol_;
  bool ask_;
  const std::atomic<bool>* interrupt_;
  int in_fd_;
  std::FILE* out_;
  bool tty_in_, tty_out_;
  bool line_mode_;
  std::string buffer_;  // bytes read past the last line (input from a pipe or file)
  bool status_shown_{false};
  bool announced_{false};  // off a terminal: the countdown / rest line was written
  bool resting_{false};    // a rest is shown (its first tick discarded the keys typed before)
  std::optional<std::pair<model::Task, model::Condition>> banner_;  // the equipment last announced
  double limit_s_{0};
  std::string note_;
  AutoOperator auto_;
  // The fixed screen.
  std::recursive_mutex mutex_;  // the model and the drawing (OnLive may come from the executor's thread)
  ScreenMode screen_mode_;
  EchoOff echo_off_;    // line mode's echo off (Quiet)
  bool quiet_{false};   // between the countdown and the next prompt
  ScreenModel model_;
  std::string title_;
  int cols_{0}, rows_{0};
  std::int64_t drawn_us_{0};
  std::size_t logged_{0};
  bool not_started_{false};  // the last preflight found something missing: FAULT at the next prompt  //
                             // model_.messages printed on the normal screen so far
};

}  // namespace slb::protocol
