#include "protocol/terminal_console.h"

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <string>

#include "common/text.h"

namespace slb::protocol {

TerminalConsole::TerminalConsole(const Protocol& protocol, bool ask, const std::atomic<bool>* interrupt, int in_fd,
                                 std::FILE* out)
    : protocol_(protocol),
      ask_(ask),
      interrupt_(interrupt),
      in_fd_(in_fd),
      out_(out),
      tty_in_(::isatty(in_fd) != 0),
      tty_out_(::isatty(::fileno(out)) != 0) {}

std::string TerminalConsole::Describe(const lab::TrialPlan& plan) const {
  return protocol_.TaskLabel(plan.task) + " / " + protocol_.ConditionLabel(plan.condition) +
         " / repetition " + std::to_string(plan.repetition) + " of " + std::to_string(plan.repetitions);
}

std::string TerminalConsole::Banner(model::Condition c) const {
  const std::string label = protocol_.ConditionLabel(c);
  const std::string canonical(model::ConditionName(c));
  return (label == canonical ? label : label + " (" + canonical + ")") + ": " + std::string(model::EquipmentText(c));
}

void TerminalConsole::Status(const std::string& text) {
  if (!tty_out_) return;
  std::fprintf(out_, "\r\033[K%s", text.c_str());  // carriage return, erase to the end of the line
  std::fflush(out_);
  status_shown_ = true;
}

void TerminalConsole::EndStatus() {
  if (status_shown_) std::fputs("\n", out_);
  status_shown_ = false;
}

void TerminalConsole::DiscardTypeAhead() {
  if (!tty_in_) return;  // scripted input (a pipe, a file) is meant to be read
  ::tcflush(in_fd_, TCIFLUSH);
  buffer_.clear();
}

TerminalConsole::Read TerminalConsole::ReadLine(std::string* line) {
  std::fflush(out_);
  for (;;) {
    const std::size_t nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      *line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      if (!line->empty() && line->back() == '\r') line->pop_back();
      return Read::kLine;
    }
    if (Interrupted()) return Read::kInterrupted;
    pollfd p{in_fd_, POLLIN, 0};
    const int rc = ::poll(&p, 1, 100);  // wakes up to look at the interrupt flag
    if (rc < 0 && errno == EINTR) continue;
    if (rc <= 0) continue;
    char chunk[512];
    const ssize_t n = ::read(in_fd_, chunk, sizeof(chunk));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (buffer_.empty()) return Read::kEnd;
      *line = buffer_;  // a last line without its newline
      buffer_.clear();
      return Read::kLine;
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

bool TerminalConsole::Confirm(const std::string& question, bool* quit) {
  for (;;) {
    DiscardTypeAhead();
    std::fprintf(out_, "  %s? y = yes (a note may follow: y <note>), Enter = no > ", question.c_str());
    std::string line;
    const Read r = ReadLine(&line);
    if (r != Read::kLine) {
      std::fputs(r == Read::kInterrupted ? "\n  interrupted: quit\n" : "\n  end of input: quit\n", out_);
      *quit = true;
      return false;
    }
    if (line.empty() || line == "n" || line == "no") return false;
    if (line != "y" && line.rfind("y ", 0) != 0 && line != "yes" && line.rfind("yes ", 0) != 0) {
      std::fprintf(out_, "  '%s'? answer y or press Enter\n", Escaped(line).c_str());
      continue;
    }
    std::string note = line.substr(line.find(' ') == std::string::npos ? line.size() : line.find(' ') + 1);
    while (!note.empty() && note.front() == ' ') note.erase(0, 1);
    if (const auto reason = UnprintableReason(note)) {
      std::fprintf(out_, "  note refused: '%s' %s; type it again without control keys\n", Escaped(note).c_str(),
                   reason->c_str());
      continue;
    }
    if (note.size() > 500) {
      std::fputs("  note refused: more than 500 characters\n", out_);
      continue;
    }
    note_ = note;
    return true;
  }
}

std::string TerminalConsole::TakeNote() {
  std::string n;
  n.swap(note_);
  return n;
}

std::string TerminalConsole::RedoOffer(const OperatorPrompt& p) const {
  if (p.redo_plan == nullptr) return "";
  return "r = redo trial " + std::to_string(*p.redo_index + 1) + " (" + Describe(*p.redo_plan) +
         (p.redo_from_earlier_run ? ", done in an earlier run" : "") + ") as attempt " +
         std::to_string(p.redo_attempt);
}

OperatorAction TerminalConsole::Decide(const OperatorPrompt& p) {
  EndStatus();
  note_.clear();
  if (p.plan == nullptr) return DecideAfterLast(p);
  ShowTrial(p);
  if (!ask_) {
    const OperatorAction a = auto_.Decide(p);
    std::fprintf(out_, "  --yes: %s\n",
                 a == OperatorAction::kStart  ? "start"
                 : a == OperatorAction::kNext ? "leave for a later run"
                                              : "quit");
    std::fflush(out_);
    return a;
  }
  return AskAboutTrial(p);
}

OperatorAction TerminalConsole::DecideAfterLast(const OperatorPrompt& p) {
  if (!ask_ || p.redo_plan == nullptr) return OperatorAction::kQuit;
  for (;;) {
    DiscardTypeAhead();
    std::fprintf(out_, "\nall %d trials done.\n  %s\n  Enter = finish > ", p.total, RedoOffer(p).c_str());
    std::string line;
    const Read r = ReadLine(&line);
    if (r != Read::kLine) {
      std::fputs(r == Read::kInterrupted ? "\n  interrupted: finish\n" : "\n", out_);
      return OperatorAction::kQuit;
    }
    if (line.empty()) return OperatorAction::kQuit;
    if (line == "r") {
      bool quit = false;
      if (Confirm("redo trial " + std::to_string(*p.redo_index + 1), &quit)) return OperatorAction::kRedo;
      if (quit) return OperatorAction::kQuit;
      continue;
    }
    std::fprintf(out_, "  '%s'? ", Escaped(line).c_str());
  }
}

void TerminalConsole::ShowTrial(const OperatorPrompt& p) {
  const auto& plan = *p.plan;
  const std::pair<model::Task, model::Condition> equipment{plan.task, plan.condition};
  if (!banner_ || *banner_ != equipment) {
    const bool condition_changed = !banner_ || banner_->second != plan.condition;
    const bool task_changed = !banner_ || banner_->first != plan.task;
    std::fprintf(out_, "\n=== %s%s ===\n", Banner(plan.condition).c_str(),
                 condition_changed && banner_ ? "  (equipment change)" : "");
    for (const auto& task : protocol_.tasks) {
      if (!task_changed || task.task != plan.task) continue;
      std::fprintf(out_, "  task %s\n", protocol_.TaskLabel(task.task).c_str());
      if (!task.stance.empty()) std::fprintf(out_, "  stance: %s\n", task.stance.c_str());
      if (!task.description.empty()) std::fprintf(out_, "  what: %s\n", task.description.c_str());
    }
    banner_ = equipment;
  }
  // One numbering everywhere: "trial N" is the protocol's trial N (what the prompt, the messages,
  // `session status` and the lab's processes say); the repetition is the task x condition's.
  std::fprintf(out_, "\ntrial %d of %d: %s, attempt %d   (%d of %d done)\n", plan.index + 1, p.total,
               Describe(plan).c_str(), p.attempt, p.done, p.total);
  if (p.faults_in_a_row > 0) {
    std::fprintf(out_, "  the last attempt faulted (%d in a row): %s\n", p.faults_in_a_row,
                 p.last_fault.c_str());
  }
  if (p.after_abort) std::fputs("  the last attempt was aborted; Enter runs this trial again\n", out_);
}

OperatorAction TerminalConsole::AskAboutTrial(const OperatorPrompt& p) {
  using A = OperatorAction;
  const auto& plan = *p.plan;
  const std::string redo = RedoOffer(p);
  for (;;) {
    DiscardTypeAhead();
    std::fprintf(out_, "  Enter = start trial %d, s = skip, n = later, q = quit%s%s\n  > ", plan.index + 1,
                 redo.empty() ? "" : ",\n  ", redo.c_str());
    std::string line;
    const Read r = ReadLine(&line);
    if (r != Read::kLine) {
      std::fputs(r == Read::kInterrupted ? "\n  interrupted: quit\n" : "\n  end of input: quit\n", out_);
      return A::kQuit;
    }
    bool quit = false;
    if (line.empty()) return A::kStart;
    if (line == "q") return A::kQuit;
    if (line == "n") return A::kNext;
    if (line == "s") {
      if (Confirm("skip trial " + std::to_string(plan.index + 1) + " (" + Describe(plan) + ")", &quit))
        return A::kSkip;
    } else if (line == "r" && p.redo_plan != nullptr) {
      if (Confirm("redo trial " + std::to_string(*p.redo_index + 1) + " as attempt " +
                      std::to_string(p.redo_attempt) + " (the earlier attempt is kept as superseded)",
                  &quit)) {
        return A::kRedo;
      }
    } else {
      std::fprintf(out_, "  '%s'? ", Escaped(line).c_str());
      continue;
    }
    if (quit) return A::kQuit;
  }
}

void TerminalConsole::OnCountdown(const lab::TrialPlan&, int left) {
  if (tty_out_) {
    Status("  starting in " + std::to_string(left) + " s (Ctrl-C = back to the prompt)");
  } else if (!announced_) {
    std::fprintf(out_, "  starting in %d s\n", left);
    std::fflush(out_);
    announced_ = true;
  }
}

void TerminalConsole::OnRest(const lab::TrialPlan* next, int left) {
  if (left <= 0) {
    if (tty_out_) Status("  rest over");
    announced_ = false;
    resting_ = false;
    return;
  }
  if (!resting_) {
    DiscardTypeAhead();  // an Enter typed during the trial does not end the rest
    resting_ = true;
  }
  const std::string what =
      "  rest " + std::to_string(left) + " s" +
      (next ? ", next: trial " + std::to_string(next->index + 1) + " (" + Describe(*next) + ")" : "") +
      (tty_in_ ? " (Enter or Ctrl-C ends the rest)" : " (Ctrl-C ends the rest)");
  if (tty_out_) {
    Status(what);
  } else if (!announced_) {
    std::fprintf(out_, "%s\n", what.c_str());
    std::fflush(out_);
    announced_ = true;
  }
}

// Only a terminal's Enter ends a rest: scripted input (a pipe, a file) holds the answers to the
// prompts, one line each, and is left for them.
bool TerminalConsole::RestEndRequested() {
  if (!tty_in_ || !resting_) return false;
  pollfd p{in_fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) <= 0) return false;
  char chunk[256];
  const ssize_t n = ::read(in_fd_, chunk, sizeof(chunk));
  if (n <= 0) return false;
  buffer_.append(chunk, static_cast<std::size_t>(n));
  const bool enter = buffer_.find('\n') != std::string::npos || buffer_.find('\r') != std::string::npos;
  if (enter) buffer_.clear();  // the Enter that ended the rest answers no prompt
  return enter;
}

void TerminalConsole::OnTrialStarted(const lab::TrialPlan& plan, std::int64_t trial_id, int attempt) {
  EndStatus();
  announced_ = false;
  limit_s_ = plan.max_duration_s;
  std::fprintf(out_, "  running trial %d, attempt %d (Ctrl-C aborts; stored as database id %lld)\n",
               plan.index + 1, attempt, static_cast<long long>(trial_id));
  std::fflush(out_);
}

void TerminalConsole::OnLive(const lab::LiveStatus& s) {
  char line[320];
  char mocap[48] = "mocap -";
  if (std::isfinite(s.mocap_hz)) std::snprintf(mocap, sizeof(mocap), "mocap %3.0f Hz", s.mocap_hz);
  char occluded[32] = "";
  if (s.occluded_markers >= 0) std::snprintf(occluded, sizeof(occluded), ", %d occluded", s.occluded_markers);
  char plates[32] = "plates -";
  if (std::isfinite(s.plate_load_n)) std::snprintf(plates, sizeof(plates), "plates %4.0f N", s.plate_load_n);
  std::snprintf(line, sizeof(line),
                "  t %.1f/%.1f s  belt %+6.3f m/s  button %-4s  CoM-SUP %6.1f mm  controller %s  |  %s%s  %s", s.t_s,
                limit_s_, s.belt_speed_mps, s.button_pressed ? "down" : "up", 1000.0 * s.com_sup_m,
                std::string(lab::ControllerStateName(s.controller_state)).c_str(), mocap, occluded, plates);
  Status(line);
}

void TerminalConsole::OnTrialFinished(const lab::TrialPlan&, const TrialResult& r) {
  EndStatus();
  std::fprintf(out_, "  -> %s: %s after %.3f s%s%s\n", std::string(model::TrialStatusName(r.status)).c_str(),
               std::string(model::StopReasonName(r.outcome.reason)).c_str(), r.outcome.duration_s,
               r.outcome.detail.empty() ? "" : ": ", r.outcome.detail.c_str());
  std::fflush(out_);
}

void TerminalConsole::OnSkipped(const lab::TrialPlan& plan) {
  EndStatus();
  std::fprintf(out_, "  skipped %s\n", Describe(plan).c_str());
}

void TerminalConsole::OnMessage(const std::string& text) {
  EndStatus();
  std::fprintf(out_, "  %s\n", text.c_str());
  std::fflush(out_);
}

}  // namespace slb::protocol
