#include "protocol/screen.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lab/fault_report.h"

namespace slb::protocol {

const char* ScreenStateName(ScreenState s) {
  switch (s) {
    case ScreenState::kReady:
      return "READY";
    case ScreenState::kCountdown:
      return "COUNTDOWN";
    case ScreenState::kRunning:
      return "RUNNING";
    case ScreenState::kStopping:
      return "STOPPING";
    case ScreenState::kRest:
      return "REST";
    case ScreenState::kFault:
      return "FAULT";
  }
  return "?";
}

namespace {

// SGR parameters: the banner's background per state, the streams' foreground.
const char* BannerColour(ScreenState s) {
  switch (s) {
    case ScreenState::kReady:
      return "1;30;42";  // green
    case ScreenState::kCountdown:
      return "1;30;43";  // yellow
    case ScreenState::kRunning:
      return "1;97;44";  // blue
    case ScreenState::kStopping:
      return "1;97;45";  // magenta
    case ScreenState::kRest:
      return "1;30;46";  // cyan
    case ScreenState::kFault:
      return "1;97;41";  // red
  }
  return "0";
}
constexpr const char* kGreen = "32";
constexpr const char* kRed = "1;31";
constexpr const char* kDim = "2";
constexpr const char* kBold = "1";

// Characters of UTF-8 text (code points; every character of this screen is one column wide).
int Width(const std::string& s) {
  int n = 0;
  for (const unsigned char c : s) n += (c & 0xC0) != 0x80 ? 1 : 0;
  return n;
}
// The first `n` characters of `s`.
std::string Head(const std::string& s, int n) {
  std::size_t i = 0;
  int seen = 0;
  while (i < s.size()) {
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) {
      if (seen == n) break;
      ++seen;
    }
    ++i;
  }
  return s.substr(0, i);
}

// One row of the frame, clipped to its width; segments may carry an SGR colour.
class Row {
 public:
  explicit Row(int width) : width_(width) {}
  Row& Add(const std::string& text, const char* sgr = nullptr) {
    const int room = width_ - used_;
    if (room <= 0 || text.empty()) return *this;
    const std::string t = Head(text, room);
    if (sgr != nullptr) {
      text_ += std::string("\033[") + sgr + "m" + t + "\033[0m";
    } else {
      text_ += t;
    }
    used_ += Width(t);
    return *this;
  }
  Row& PadTo(int column) {
    if (used_ < column) Add(std::string(static_cast<std::size_t>(column - used_), ' '));
    return *this;
  }
  const std::string& text() const { return text_; }

 private:
  int width_, used_{0};
  std::string text_;
};

// The frame: rows placed by absolute positioning, each erased to its end.
class Frame {
 public:
  Frame(int cols, int rows) : cols_(cols), rows_(rows) {}
  // Row `r` (1-based), starting at column `c` (1-based): the text is placed there.
  void Put(int r, int c, const Row& row) {
    if (r < 1 || r > rows_) return;
    pieces_.push_back({r, c, row.text()});
  }
  std::string Draw(int cursor_row, int cursor_col, bool show_cursor) const {
    std::string out = "\033[?25l\033[0m";  // cursor hidden while drawing
    for (int r = 1; r <= rows_; ++r) {     // each row erased and drawn at once (no flicker of a blank frame)
      out += "\033[" + std::to_string(r) + ";1H\033[K";
      for (const auto& p : pieces_) {
        if (p.r == r) out += "\033[" + std::to_string(p.r) + ";" + std::to_string(p.c) + "H" + p.text;
      }
    }
    out += "\033[" + std::to_string(cursor_row) + ";" + std::to_string(std::min(cursor_col, cols_ - 1)) + "H";
    if (show_cursor) out += "\033[?25h";
    return out;
  }

 private:
  struct Piece {
    int r, c;
    std::string text;
  };
  int cols_, rows_;
  std::vector<Piece> pieces_;
};

std::string Hz(double hz) {
  if (!std::isfinite(hz)) return "-";
  char t[32];
  std::snprintf(t, sizeof(t), "%.0f Hz", hz);
  return t;
}

// What the arms are doing, from their own status (arm_status_t.state) and the commands heard:
// an active arm commanded is driven; an active arm without commands holds (its driver brakes on
// stale commands).
std::string ArmsText(const lab::LiveStatus& s) {
  if (s.num_arms <= 0) return "none (no backpack)";
  const double commands = s.rate(lab::LiveStream::kArmCommands);
  std::vector<std::string> words;
  for (int a = 0; a < s.num_arms; ++a) {
    const int st = s.arm_state[static_cast<std::size_t>(a)];
    std::string word = st < 0 ? "no status" : lab::ArmStateWord(st);
    if (st == 2) word += std::isfinite(commands) && commands > 0 ? ", driven" : ", holding";
    words.push_back(word);
  }
  if (std::all_of(words.begin(), words.end(), [&](const std::string& w) { return w == words.front(); })) {
    return (words.size() > 1 ? std::to_string(words.size()) + " x " : "") + words.front();
  }
  std::string text;
  for (std::size_t a = 0; a < words.size(); ++a) text += (a > 0 ? " | " : "") + words[a];
  return text;
}

}  // namespace

std::vector<std::string> WrapText(const std::string& text, int width) {
  std::vector<std::string> lines;
  if (width <= 0) return lines;
  std::string rest = text;
  while (Width(rest) > width) {
    const std::string head = Head(rest, width + 1);
    std::size_t cut = head.rfind(' ');
    if (cut == std::string::npos || cut == 0) {
      const std::string piece = Head(rest, width);
      lines.push_back(piece);
      rest.erase(0, piece.size());
    } else {
      lines.push_back(rest.substr(0, cut));
      rest.erase(0, cut + 1);
    }
    while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
  }
  if (!rest.empty() || lines.empty()) lines.push_back(rest);
  return lines;
}

namespace {

// Where things go on a terminal of cols x rows.
struct Layout {
  Layout(const ScreenModel& m, int c, int r)
      : cols(c),
        rows(r),
        width(c - 1),  // never the last column: a full row would leave the cursor pending a wrap
        wide(c >= 120),
        list_width(wide ? 46 : 0),
        left(wide ? width - list_width - 2 : width),
        half(std::max(38, left / 2)),
        live(m.have_live && (m.state == ScreenState::kRunning || m.state == ScreenState::kStopping)) {}
  int cols, rows, width;
  bool wide;
  int list_width;  // the trial list's column (wide screens)
  int left;        // the width left of it
  int half;        // the streams' table | the equipment's state
  bool live;       // a trial runs: the live values, coloured
};

const char* MarkColour(char mark) {
  return mark == '>' ? kBold : mark == '!' ? kRed : mark == '+' ? kGreen : nullptr;
}

// Rows 1-5: the banner, the trial, its equipment, the detail, a rule.
void DrawHeading(const ScreenModel& m, const Layout& l, Frame* f) {
  Row banner(l.width);
  banner.Add(std::string(" ") + ScreenStateName(m.state) + " ", BannerColour(m.state))
      .Add("  ")
      .Add(m.heading, kBold);
  f->Put(1, 1, banner);
  f->Put(2, 1, Row(l.width).Add("  " + m.trial));
  f->Put(3, 1, Row(l.width).Add("  " + m.equipment));
  f->Put(4, 1, Row(l.width).Add("  " + m.detail));
  f->Put(5, 1, Row(l.width).Add(std::string(static_cast<std::size_t>(l.width), '-'), kDim));
}

// Rows 6-13, left: each stream's rate against its nominal rate, green / red while a trial runs.
void DrawStreams(const ScreenModel& m, const Layout& l, Frame* f) {
  f->Put(6, 1,
         Row(l.left).Add(l.live ? "  stream        rate      nominal"
                                : "  stream        rate      nominal   (last trial; idle between trials)",
                         kDim));
  for (int k = 0; k < lab::kNumLiveStreams; ++k) {
    const auto s = static_cast<lab::LiveStream>(k);
    const double rate = m.have_live ? m.live.rate(s) : std::nan("");
    const double nominal = m.have_live ? m.live.nominal(s) : 0.0;
    const char* colour = kDim;
    if (l.live && nominal > 0 && std::isfinite(rate)) colour = rate >= 0.8 * nominal ? kGreen : kRed;
    char line[96];
    std::snprintf(line, sizeof(line), "  %-13s %8s  %s", std::string(lab::LiveStreamName(s)).c_str(),
                  Hz(rate).c_str(), nominal > 0 ? Hz(nominal).c_str() : "not expected");
    f->Put(7 + k, 1, Row(l.half).Add(line, colour));
  }
}

// Rows 7-12, right of the streams: the belt, the button, the arms, the controller, CoM-SUP, plates.
void DrawEquipment(const ScreenModel& m, const Layout& l, Frame* f) {
  const lab::LiveStatus& s = m.live;
  auto put = [&](int row, const std::string& label, const std::string& value, const char* colour = nullptr) {
    Row r(l.left - l.half);
    r.Add(label, kDim).PadTo(12).Add(value, colour);
    f->Put(row, l.half + 1, r);
  };
  if (!m.have_live) {
    put(7, "belt", "no trial yet (it starts only after Enter and the countdown)");
    put(9, "arms", "no trial yet");
    return;
  }
  if (!l.live) {  // between trials: what the last trial's own status said at its end
    put(7, "belt", "commanded off at the end of the last trial", kDim);
    put(9, "arms", ArmsText(s) + " at the end of the last trial", kDim);
    put(10, "controller", "no trial running", kDim);
    return;
  }
  char text[128];
  const bool at_rest = std::abs(s.belt_speed_mps) < 0.005;
  std::snprintf(text, sizeof(text), "%+.3f m/s%s", s.belt_speed_mps, at_rest ? " (at rest)" : " (moving)");
  put(7, "belt", text, at_rest ? nullptr : kBold);
  put(8, "button", s.button_pressed ? "pressed" : "released");
  put(9, "arms", ArmsText(s));
  put(10, "controller", std::string(lab::ControllerStateName(s.controller_state)));
  if (std::isfinite(s.com_sup_m)) {
    std::snprintf(text, sizeof(text), "%.1f mm", 1000.0 * s.com_sup_m);
    put(11, "CoM-SUP", text);
  } else {
    put(11, "CoM-SUP", "- (hips or backpack not seen)");
  }
  const std::string load = std::isfinite(s.plate_load_n)
                               ? std::to_string(static_cast<int>(std::lround(s.plate_load_n))) + " N"
                               : "-";
  const std::string occluded =
      s.occluded_markers >= 0 ? std::to_string(s.occluded_markers) + " markers occluded" : "no frame";
  put(12, "plates", load + ", " + occluded);
}

// The trial list around the trial shown: a strip on row 14 (narrow) or a column on the right
// (wide). Returns the first row of the messages below it.
int DrawTrials(const ScreenModel& m, const Layout& l, Frame* f) {
  int current = 0, done = 0;
  for (std::size_t i = 0; i < m.trials.size(); ++i) {
    if (m.trials[i].mark == '>') current = static_cast<int>(i);
    done += (m.trials[i].mark == '+' || m.trials[i].mark == 's') ? 1 : 0;
  }
  const int n = static_cast<int>(m.trials.size());
  char head[64];
  if (!l.wide) {
    Row r(l.width);
    std::snprintf(head, sizeof(head), "  trials %d of %d done  ", done, n);
    r.Add(head, kDim);
    const int room = l.width - Width(head) - 2;
    const int first = n <= room ? 0 : std::clamp(current - room / 2, 0, n - room);
    for (int i = first; i < std::min(n, first + room); ++i) {
      const char mark = m.trials[static_cast<std::size_t>(i)].mark;
      r.Add(std::string(1, mark), MarkColour(mark));
    }
    f->Put(14, 1, r);
    return 15;
  }
  const int col = l.width - l.list_width + 1;
  std::snprintf(head, sizeof(head), "trials  (%d of %d done)", done, n);
  f->Put(6, col, Row(l.list_width).Add(head, kDim));
  const int room = l.rows - 3 - 7 + 1;  // rows 7 .. rows-3
  const int first = n <= room ? 0 : std::clamp(current - room / 3, 0, n - room);
  for (int i = first; i < std::min(n, first + room); ++i) {
    const ScreenTrial& t = m.trials[static_cast<std::size_t>(i)];
    char line[96];
    std::snprintf(line, sizeof(line), "%c trial %2d  %s", t.mark, i + 1, t.label.c_str());
    f->Put(7 + i - first, col, Row(l.list_width).Add(line, MarkColour(t.mark)));
  }
  return 14;
}

// From row `top` to rows-3: the fault first while the state is FAULT, then the latest messages.
void DrawMessages(const ScreenModel& m, const Layout& l, int top, Frame* f) {
  const int pane_rows = l.rows - 3 - top + 1;
  std::vector<std::pair<std::string, const char*>> pane;
  if (m.state == ScreenState::kFault && !m.fault.empty()) {
    for (const auto& line : WrapText(m.fault, l.left - 2)) pane.emplace_back(line, kRed);
  }
  std::vector<std::string> recent;  // the latest lines, newest first
  for (auto it = m.messages.rbegin(); it != m.messages.rend() && static_cast<int>(recent.size()) < pane_rows;
       ++it) {
    const std::vector<std::string> lines = WrapText(*it, l.left - 2);
    for (auto line = lines.rbegin(); line != lines.rend(); ++line) recent.push_back(*line);
  }
  const int room = std::max(0, pane_rows - static_cast<int>(pane.size()));
  for (int i = std::min(room, static_cast<int>(recent.size())) - 1; i >= 0; --i) {
    pane.emplace_back(recent[static_cast<std::size_t>(i)], nullptr);
  }
  for (int i = 0; i < pane_rows && i < static_cast<int>(pane.size()); ++i) {
    const auto& [text, colour] = pane[static_cast<std::size_t>(i)];
    f->Put(top + i, 1, Row(l.left).Add("  " + text, colour));
  }
}

// The question on rows-2 and rows-1, the input on the last row; returns the cursor's column.
int DrawPrompt(const ScreenModel& m, const Layout& l, Frame* f) {
  const std::vector<std::string> q = WrapText(m.question, l.width - 2);
  for (int i = 0; i < 2 && i < static_cast<int>(q.size()); ++i) {
    f->Put(l.rows - 2 + i, 1, Row(l.width).Add("  " + q[static_cast<std::size_t>(i)], kBold));
  }
  const std::string input = m.question.empty() ? "" : "> " + m.input;
  // The input's last characters when it is longer than the row.
  const int iw = Width(input);
  const std::string shown =
      iw > l.width - 1 ? input.substr(input.size() - static_cast<std::size_t>(l.width - 1)) : input;
  f->Put(l.rows, 1, Row(l.width).Add(shown));
  return Width(shown) + 1;
}

}  // namespace

std::string RenderScreen(const ScreenModel& m, int cols, int rows) {
  Frame f(cols, rows);
  const Layout l(m, cols, rows);
  DrawHeading(m, l, &f);
  DrawStreams(m, l, &f);
  DrawEquipment(m, l, &f);
  DrawMessages(m, l, DrawTrials(m, l, &f), &f);
  const int cursor = DrawPrompt(m, l, &f);
  return f.Draw(rows, cursor, !m.question.empty());
}

}  // namespace slb::protocol
