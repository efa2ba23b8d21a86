// The experimenter's terminal during `slb session run`: the prompt before each trial (Enter =
// start, r = redo, s = skip, n = later, q = quit; skip and redo are confirmed and may carry a
// note), a banner when the equipment changes, the countdown, a live status line with the elapsed
// time against the limit, the rest between trials as a countdown, and each trial's result.
//
// Keys typed ahead (during a trial, a countdown or a rest) are discarded before every prompt on a
// terminal (tcflush), so a stray Enter can never start the next trial and the belt. An interrupt
// (Ctrl-C: the flag given, set by common/realtime's stop handlers) at a prompt means q. Lines
// redrawn in place (\r, erase to end of line) are written only to a terminal; off a terminal
// (a log file, a pipe) the live line is left out and the countdown and rest are one line each.
#pragma once

#include <atomic>
#include <cstdio>
#include <optional>
#include <string>

#include "protocol/operator_console.h"
#include "protocol/protocol.h"

namespace slb::protocol {

class TerminalConsole : public OperatorConsole {
 public:
  /// `ask`: false for --yes (every trial starts, a fault is retried once). `interrupt`: the flag
  /// Ctrl-C sets (null: none). `in_fd`/`out`: the terminal (stdin, stdout).
  TerminalConsole(const Protocol& protocol, bool ask, const std::atomic<bool>* interrupt = nullptr, int in_fd = 0,
                  std::FILE* out = stdout);
  OperatorAction Decide(const OperatorPrompt& p) override;
  std::string TakeNote() override;
  void OnCountdown(const lab::TrialPlan& plan, int left) override;
  void OnRest(const lab::TrialPlan* next, int left) override;
  bool RestEndRequested() override;
  void OnTrialStarted(const lab::TrialPlan& plan, std::int64_t trial_id, int attempt) override;
  void OnLive(const lab::LiveStatus& s) override;
  void OnTrialFinished(const lab::TrialPlan& plan, const TrialResult& r) override;
  void OnSkipped(const lab::TrialPlan& plan) override;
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
  void Status(const std::string& text);  // a line redrawn in place (terminal only)
  void EndStatus();                      // ends a status line before other output
  bool Interrupted() const { return interrupt_ != nullptr && interrupt_->load(); }

  const Protocol& protocol_;
  bool ask_;
  const std::atomic<bool>* interrupt_;
  int in_fd_;
  std::FILE* out_;
  bool tty_in_, tty_out_;
  std::string buffer_;  // bytes read past the last line (input from a pipe or file)
  bool status_shown_{false};
  bool announced_{false};  // off a terminal: the countdown / rest line was written
  bool resting_{false};    // a rest is shown (its first tick discarded the keys typed before)
  std::optional<std::pair<model::Task, model::Condition>> banner_;  // the equipment last announced
  double limit_s_{0};
  std::string note_;
  AutoOperator auto_;
};

}  // namespace slb::protocol
