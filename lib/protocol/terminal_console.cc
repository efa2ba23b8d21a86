#include "protocol/terminal_console.h"

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <string>

#include "common/clock.h"
#include "common/text.h"

namespace slb::protocol {

TerminalConsole::TerminalConsole(const Protocol& protocol, bool ask, const std::atomic<bool>* interrupt,
                                 int in_fd, std::FILE* out, bool line_mode)
    : protocol_(protocol),
      ask_(ask),
      interrupt_(interrupt),
      in_fd_(in_fd),
      out_(out),
      tty_in_(::isatty(in_fd) != 0),
      tty_out_(::isatty(::fileno(out)) != 0),
      line_mode_(line_mode) {
  if (tty_in_ && tty_out_) {
    WatchResize();
    Refresh(true);
  }
}

TerminalConsole::~TerminalConsole() { LeaveScreen(); }

void TerminalConsole::SetTitle(const std::string& title) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  title_ = title;
  Refresh(true);
}

namespace {

std::string Format(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Format(const char* format, ...) {
  char small[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(small, sizeof(small), format, args);
  va_end(args);
  if (n < 0) return "";
  if (static_cast<std::size_t>(n) < sizeof(small)) return small;
  std::string big(static_cast<std::size_t>(n) + 1, '\0');
  va_start(args, format);
  std::vsnprintf(big.data(), big.size(), format, args);
  va_end(args);
  big.resize(static_cast<std::size_t>(n));
  return big;
}

// The lines of `text` as the screen's messages: blank lines dropped, the line mode's indent too.
std::vector<std::string> MessageLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && line.front() == ' ') line.erase(0, 1);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (!line.empty()) lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

}  // namespace

void TerminalConsole::Print(const std::string& text) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  for (std::string& line : MessageLines(text)) model_.messages.push_back(std::move(line));
  if (model_.messages.size() > 2000) {  // the screen shows the latest; the log of the run is the database's
    const std::size_t drop = model_.messages.size() - 1000;
    model_.messages.erase(model_.messages.begin(),
                          model_.messages.begin() + static_cast<std::ptrdiff_t>(drop));
    logged_ = logged_ > drop ? logged_ - drop : 0;
  }
  if (screen()) {
    Refresh(true);
    return;
  }
  logged_ = model_.messages.size();
  std::fputs(text.c_str(), out_);
}

void TerminalConsole::Ask(const std::string& text) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  Quiet(false);  // the answer is echoed
  std::string q;
  for (const std::string& line : MessageLines(text)) {
    if (line == ">") continue;
    q += (q.empty() ? "" : " ") + line;
  }
  if (q.size() >= 2 && q.compare(q.size() - 2, 2, " >") == 0) q.resize(q.size() - 2);
  model_.question = q;
  model_.input.clear();
  if (screen()) {
    Refresh(true);
    return;
  }
  std::fputs(text.c_str(), out_);
}

void TerminalConsole::Refresh(bool force) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (!tty_in_ || !tty_out_) return;
  const bool resized = TakeResize();
  if (resized || force || cols_ == 0) {
    int c = 0, r = 0;
    if (TerminalSize(::fileno(out_), &c, &r)) {
      cols_ = c;
      rows_ = r;
    }
  }
  const bool want = !line_mode_ && cols_ >= 80 && rows_ >= 24;
  if (want && !screen()) {
    EnterScreen();
    return;
  }
  if (!want && screen()) {
    LeaveScreen();
    if (!model_.question.empty())
      std::fprintf(out_, "  %s\n  > %s", model_.question.c_str(), model_.input.c_str());
    std::fflush(out_);
    return;
  }
  if (!screen()) return;
  const std::int64_t now = MonotonicUs();
  if (force || resized || now - drawn_us_ >= 100000) Draw();
}

void TerminalConsole::Draw() {
  ScreenModel shown = model_;
  if (!title_.empty()) shown.heading += (shown.heading.empty() ? "" : "   ") + title_;
  const std::string frame = RenderScreen(shown, cols_, rows_);
  std::fputs(frame.c_str(), out_);
  std::fflush(out_);
  drawn_us_ = MonotonicUs();
}

void TerminalConsole::EnterScreen() {
  echo_off_.Leave();  // the screen's mode has echo off too, and saves the terminal's own modes
  screen_mode_.Enter(in_fd_, out_);
  if (!screen()) {
    Quiet(quiet_);
    return;
  }
  status_shown_ = false;
  Draw();
}

// Back on the normal screen, the messages the screen showed are printed, so the run's log stays
// in the terminal's history.
void TerminalConsole::LeaveScreen() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (!screen()) return;
  screen_mode_.Leave();
  Quiet(quiet_);  // a trial running when the terminal shrank below 80 columns: echo stays off
  for (std::size_t i = logged_; i < model_.messages.size(); ++i)
    std::fprintf(out_, "  %s\n", model_.messages[i].c_str());
  logged_ = model_.messages.size();
  std::fflush(out_);
}

void TerminalConsole::Quiet(bool on) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  quiet_ = on;
  if (on && tty_in_ && !screen()) {
    echo_off_.Enter(in_fd_);
  } else {
    echo_off_.Leave();
  }
}

void TerminalConsole::UpdateTrials(const OperatorPrompt& p) {
  if (p.trials == nullptr) return;
  model_.trials.clear();
  for (const IndexProgress& t : *p.trials) {
    ScreenTrial row;
    row.label = protocol_.TaskLabel(t.plan.task) + " " + protocol_.ConditionLabel(t.plan.condition) + " " +
                std::to_string(t.plan.repetition) + "/" + std::to_string(t.plan.repetitions);
    if (t.done) {
      row.mark = t.latest && t.latest->status == model::TrialStatus::kSkipped ? 's' : '+';
    } else if (t.latest && (t.latest->status == model::TrialStatus::kIncomplete ||
                            t.latest->status == model::TrialStatus::kAborted)) {
      row.mark = '!';
    }
    if (p.plan != nullptr && t.plan.index == p.plan->index) row.mark = '>';
    model_.trials.push_back(std::move(row));
  }
}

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
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  std::string detail = text;
  while (!detail.empty() && detail.front() == ' ') detail.erase(0, 1);
  const bool changed = detail != model_.detail;
  model_.detail = detail;
  if (screen()) {
    Refresh(changed);  // a countdown or rest tick (once a second) is drawn at once
    return;
  }
  if (!tty_out_) return;
  Refresh();  // the terminal's width now (a resize to 80 columns or more enters the screen)
  if (screen()) return;
  // Clipped to the width: a line that wrapped would scroll at every redraw.
  std::string shown = text;
  if (cols_ > 1 && static_cast<int>(shown.size()) > cols_ - 1)
    shown.resize(static_cast<std::size_t>(cols_ - 1));
  std::fprintf(out_, "\r\033[K%s", shown.c_str());  // carriage return, erase to the end of the line
  std::fflush(out_);
  status_shown_ = true;
}

void TerminalConsole::EndStatus() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (status_shown_ && !screen()) std::fputs("\n", out_);
  status_shown_ = false;
}

void TerminalConsole::DiscardTypeAhead() {
  if (!tty_in_) return;  // scripted input (a pipe, a file) is meant to be read
  ::tcflush(in_fd_, TCIFLUSH);
  buffer_.clear();
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  model_.input.clear();
}

namespace {

// Keys as the fixed screen takes them (the terminal's line editing is off): Backspace and DEL
// erase a character, Enter ends the line, escape sequences (arrows) and other control keys are
// dropped.
void EditLine(const char* keys, std::size_t n, std::string* buffer, bool* escape) {
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(keys[i]);
    if (*escape) {  // ESC [ params final, or ESC and one character
      if ((c >= 0x40 && c <= 0x7E && c != '[') || c < 0x20) *escape = false;
      continue;
    }
    if (c == 0x1B) {
      *escape = true;
    } else if (c == 0x7F || c == 0x08) {
      const std::size_t nl = buffer->rfind('\n');
      const std::size_t line_start = nl == std::string::npos ? 0 : nl + 1;
      while (buffer->size() > line_start) {
        const auto last = static_cast<unsigned char>(buffer->back());
        buffer->pop_back();
        if ((last & 0xC0) != 0x80) break;  // a whole UTF-8 character
      }
    } else if (c == '\r' || c == '\n') {
      buffer->push_back('\n');
    } else if (c >= 0x20 || c == '\t') {
      buffer->push_back(static_cast<char>(c));
    }
  }
}

}  // namespace

TerminalConsole::Read TerminalConsole::ReadLine(std::string* line) {
  std::fflush(out_);
  bool escape = false;
  for (;;) {
    const std::size_t nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      *line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      if (!line->empty() && line->back() == '\r') line->pop_back();
      std::lock_guard<std::recursive_mutex> lock(mutex_);
      model_.question.clear();
      model_.input.clear();
      Refresh(true);
      return Read::kLine;
    }
    if (Interrupted()) return Read::kInterrupted;
    Refresh();  // the screen at 10 Hz while the prompt waits; a resize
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
    if (screen()) {
      EditLine(chunk, static_cast<std::size_t>(n), &buffer_, &escape);
      std::lock_guard<std::recursive_mutex> lock(mutex_);
      model_.input = buffer_.substr(0, buffer_.find('\n'));
      Refresh(true);
    } else {
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
}

bool TerminalConsole::Confirm(const std::string& question, bool* quit) {
  for (;;) {
    DiscardTypeAhead();
    Ask(Format("  %s? y = yes (a note may follow: y <note>), Enter = no > ", question.c_str()));
    std::string line;
    const Read r = ReadLine(&line);
    if (r != Read::kLine) {
      Print(r == Read::kInterrupted ? "\n  interrupted: quit\n" : "\n  end of input: quit\n");
      *quit = true;
      return false;
    }
    if (line.empty() || line == "n" || line == "no") return false;
    if (line != "y" && line.rfind("y ", 0) != 0 && line != "yes" && line.rfind("yes ", 0) != 0) {
      Print(Format("  '%s'? answer y or press Enter\n", Escaped(line).c_str()));
      continue;
    }
    std::string note = line.substr(line.find(' ') == std::string::npos ? line.size() : line.find(' ') + 1);
    while (!note.empty() && note.front() == ' ') note.erase(0, 1);
    if (const auto reason = UnprintableReason(note)) {
      Print(Format("  note refused: '%s' %s; type it again without control keys\n", Escaped(note).c_str(),
                   reason->c_str()));
      continue;
    }
    if (note.size() > 500) {
      Print("  note refused: more than 500 characters\n");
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
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    UpdateTrials(p);
    // FAULT while the trial shown faulted last time or could not be started (model_.fault says why).
    model_.state = p.faults_in_a_row > 0 || not_started_ ? ScreenState::kFault : ScreenState::kReady;
    if (p.faults_in_a_row == 0 && !not_started_) model_.fault.clear();
    not_started_ = false;
    model_.detail =
        p.plan != nullptr ? "waiting for the experimenter (Enter starts the countdown)" : "every trial done";
  }
  if (p.plan == nullptr) return DecideAfterLast(p);
  ShowTrial(p);
  if (!ask_) {
    const OperatorAction a = auto_.Decide(p);
    Print(Format("  --yes: %s\n", a == OperatorAction::kStart  ? "start"
                                  : a == OperatorAction::kNext ? "leave for a later run"
                                                               : "quit"));
    std::fflush(out_);
    return a;
  }
  return AskAboutTrial(p);
}

OperatorAction TerminalConsole::DecideAfterLast(const OperatorPrompt& p) {
  if (!ask_ || p.redo_plan == nullptr) return OperatorAction::kQuit;
  for (;;) {
    DiscardTypeAhead();
    Print(Format("\nall %d trials done.\n", p.total));
    Ask(Format("  %s\n  Enter = finish > ", RedoOffer(p).c_str()));
    std::string line;
    const Read r = ReadLine(&line);
    if (r != Read::kLine) {
      Print(r == Read::kInterrupted ? "\n  interrupted: finish\n" : "\n");
      return OperatorAction::kQuit;
    }
    if (line.empty()) return OperatorAction::kQuit;
    if (line == "r") {
      bool quit = false;
      if (Confirm("redo trial " + std::to_string(*p.redo_index + 1), &quit)) return OperatorAction::kRedo;
      if (quit) return OperatorAction::kQuit;
      continue;
    }
    Print(Format("  '%s'? ", Escaped(line).c_str()));
  }
}

void TerminalConsole::ShowTrial(const OperatorPrompt& p) {
  const auto& plan = *p.plan;
  const std::pair<model::Task, model::Condition> equipment{plan.task, plan.condition};
  if (!banner_ || *banner_ != equipment) {
    const bool condition_changed = !banner_ || banner_->second != plan.condition;
    const bool task_changed = !banner_ || banner_->first != plan.task;
    Print(Format("\n=== %s%s ===\n", Banner(plan.condition).c_str(),
                 condition_changed && banner_ ? "  (equipment change)" : ""));
    for (const auto& task : protocol_.tasks) {
      if (!task_changed || task.task != plan.task) continue;
      Print(Format("  task %s\n", protocol_.TaskLabel(task.task).c_str()));
      if (!task.stance.empty()) Print(Format("  stance: %s\n", task.stance.c_str()));
      if (!task.description.empty()) Print(Format("  what: %s\n", task.description.c_str()));
    }
    banner_ = equipment;
  }
  // One numbering everywhere: "trial N" is the protocol's trial N (what the prompt, the messages,
  // `session status` and the lab's processes say); the repetition is the task x condition's.
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    model_.heading = Format("trial %d of %d, attempt %d   (%d of %d done)", plan.index + 1, p.total,
                            p.attempt, p.done, p.total);
    model_.trial = Describe(plan);
    model_.equipment = Banner(plan.condition);
    if (p.faults_in_a_row > 0 && model_.fault.empty()) model_.fault = p.last_fault;
  }
  Print(Format("\ntrial %d of %d: %s, attempt %d   (%d of %d done)\n", plan.index + 1, p.total,
               Describe(plan).c_str(), p.attempt, p.done, p.total));
  if (p.faults_in_a_row > 0) {
    // On the screen the fault's text stands above the messages while the state is FAULT.
    Print(screen() ? Format("  the last attempt faulted (%d in a row)\n", p.faults_in_a_row)
                   : Format("  the last attempt faulted (%d in a row): %s\n", p.faults_in_a_row,
                            p.last_fault.c_str()));
  }
  if (p.after_abort) Print("  the last attempt was aborted; Enter runs this trial again\n");
}

OperatorAction TerminalConsole::AskAboutTrial(const OperatorPrompt& p) {
  using A = OperatorAction;
  const auto& plan = *p.plan;
  const std::string redo = RedoOffer(p);
  for (;;) {
    DiscardTypeAhead();
    Ask(Format("  Enter = start trial %d, s = skip, n = later, q = quit%s%s\n  > ", plan.index + 1,
               redo.empty() ? "" : ",\n  ", redo.c_str()));
    std::string line;
    const Read r = ReadLine(&line);
    if (r != Read::kLine) {
      Print(r == Read::kInterrupted ? "\n  interrupted: quit\n" : "\n  end of input: quit\n");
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
      Print(Format("  '%s'? ", Escaped(line).c_str()));
      continue;
    }
    if (quit) return A::kQuit;
  }
}

void TerminalConsole::OnCountdown(const lab::TrialPlan&, int left) {
  Quiet(true);
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    model_.state = ScreenState::kCountdown;
  }
  if (tty_out_) {
    Status("  starting in " + std::to_string(left) + " s (Ctrl-C = back to the prompt)");
  } else if (!announced_) {
    Print(Format("  starting in %d s\n", left));
    std::fflush(out_);
    announced_ = true;
  }
}

void TerminalConsole::OnRest(const lab::TrialPlan* next, int left) {
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    if (left > 0 && model_.state != ScreenState::kFault) model_.state = ScreenState::kRest;
  }
  if (left <= 0) {
    if (tty_out_) Status("  rest over");
    announced_ = false;
    resting_ = false;
    return;
  }
  Quiet(true);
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
    Print(what + "\n");
    std::fflush(out_);
    announced_ = true;
  }
}

// Only a terminal's Enter ends a rest: scripted input (a pipe, a file) holds the answers to the
// prompts, one line each, and is left for them.
bool TerminalConsole::RestEndRequested() {
  Refresh();  // the screen at 10 Hz during the rest (asked every 50 ms)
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
  Quiet(true);
  EndStatus();
  announced_ = false;
  limit_s_ = plan.max_duration_s;
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    model_.state = ScreenState::kRunning;
    model_.have_live = false;
    model_.fault.clear();
    model_.detail = "starting the belt (Ctrl-C aborts)";
  }
  Print(Format("  running trial %d, attempt %d (Ctrl-C aborts; stored as database id %lld)\n", plan.index + 1,
               attempt, static_cast<long long>(trial_id)));
  std::fflush(out_);
}

void TerminalConsole::OnLive(const lab::LiveStatus& s) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  model_.live = s;
  model_.have_live = true;
  model_.state = s.stopping ? ScreenState::kStopping : ScreenState::kRunning;
  if (screen()) {
    model_.detail =
        s.stopping ? Format("t %.1f / %.1f s: the belt is stopping (waiting for the treadmill to confirm)",
                            s.t_s, limit_s_)
                   : Format("t %.1f / %.1f s   (Ctrl-C aborts the trial)", s.t_s, limit_s_);
    Refresh(true);
    return;
  }
  if (s.stopping) return;
  char line[320];
  char mocap[48] = "mocap -";
  const double mocap_hz = s.rate(lab::LiveStream::kMocap);
  if (std::isfinite(mocap_hz)) std::snprintf(mocap, sizeof(mocap), "mocap %3.0f Hz", mocap_hz);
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

void TerminalConsole::OnTrialFinished(const lab::TrialPlan& plan, const TrialResult& r) {
  EndStatus();
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    const bool fault = r.outcome.reason == model::StopReason::kFault;
    model_.state = fault ? ScreenState::kFault : ScreenState::kReady;
    model_.fault = fault ? r.outcome.detail : "";
    model_.detail = Format("trial %d ended after %.1f s: %s", plan.index + 1, r.outcome.duration_s,
                           std::string(model::TrialStatusName(r.status)).c_str());
    const auto i = static_cast<std::size_t>(plan.index);
    if (i < model_.trials.size())
      model_.trials[i].mark = r.status == model::TrialStatus::kCompleted ? '+' : '!';
  }
  Print(Format("  -> %s: %s after %.3f s%s%s\n", std::string(model::TrialStatusName(r.status)).c_str(),
               std::string(model::StopReasonName(r.outcome.reason)).c_str(), r.outcome.duration_s,
               r.outcome.detail.empty() ? "" : ": ", r.outcome.detail.c_str()));
  std::fflush(out_);
}

void TerminalConsole::OnSkipped(const lab::TrialPlan& plan) {
  EndStatus();
  Print(Format("  skipped %s\n", Describe(plan).c_str()));
}

void TerminalConsole::OnNotStarted(const lab::TrialPlan& plan, const std::string& missing) {
  const std::string text = "trial " + std::to_string(plan.index + 1) + " not started: " + missing;
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    model_.fault = text;
    not_started_ = true;
  }
  OnMessage(text);
}

void TerminalConsole::OnMessage(const std::string& text) {
  EndStatus();
  Print("  " + text + "\n");
  std::fflush(out_);
}

}  // namespace slb::protocol
