// A small terminal emulator of exactly the escape sequences the experimenter's screen may emit
// (lib/protocol/screen.h), written from the ECMA-48 / xterm definitions, not from the screen's
// code: CUP (ESC [ r ; c H), EL (ESC [ K, to the end of the line), ED (ESC [ 2 J), SGR (ESC [ ... m:
// 0 reset, 1 bold, 2 dim, 30-37 / 90-97 foreground, 40-47 background), the alternate screen
// (ESC [ ? 1049 h / l) and the cursor's visibility (ESC [ ? 25 h / l); CR, LF and printable UTF-8.
// Anything else is counted as unknown (a test asserts there is none). It counts what would make
// a real terminal scroll or wrap while the alternate screen is shown: a line feed on the last
// row, a character written past the last column, a scroll region (ESC [ ... r).
#pragma once

#include <string>
#include <vector>

namespace slb::protocol::testing {

class ScreenEmulator {
 public:
  struct Cell {
    std::string ch{" "};
    int fg{0}, bg{0};  // SGR colour numbers (0: default)
    bool bold{false};
  };

  ScreenEmulator(int cols, int rows) { Resize(cols, rows); }
  void Resize(int cols, int rows) {
    cols_ = cols;
    rows_ = rows;
    Clear();
  }

  void Feed(const std::string& bytes) {
    for (const char c : bytes) Byte(static_cast<unsigned char>(c));
  }

  bool alternate() const { return alternate_; }
  int times_entered() const { return entered_; }
  int times_left() const { return left_; }
  int scrolls() const { return scrolls_; }        // line feeds on the last row (alternate screen)
  int wraps() const { return wraps_; }            // characters past the last column (alternate screen)
  int line_feeds() const { return line_feeds_; }  // any line feed while the alternate screen is shown
  int scroll_regions() const { return scroll_regions_; }
  const std::vector<std::string>& unknown() const { return unknown_; }
  int cursor_row() const { return row_ + 1; }

  /// Row r (1-based) as text.
  std::string Row(int r) const {
    std::string s;
    if (r < 1 || r > rows_) return s;
    for (const Cell& c : cells_[static_cast<std::size_t>(r - 1)]) s += c.ch;
    return s;
  }
  const Cell& At(int r, int c) const {
    return cells_[static_cast<std::size_t>(r - 1)][static_cast<std::size_t>(c - 1)];
  }
  /// The first row (1-based) that contains `text`, 0 when none.
  int Find(const std::string& text) const {
    for (int r = 1; r <= rows_; ++r) {
      if (Row(r).find(text) != std::string::npos) return r;
    }
    return 0;
  }
  /// The cell at the start of `text` in row r (its colours); r must contain it.
  const Cell& CellOf(int r, const std::string& text) const {
    const std::string row = Row(r);
    const std::size_t at = row.find(text);
    // Cells hold one character each: count the characters before the match.
    int col = 1;
    for (std::size_t i = 0; i < at; ++i) col += (static_cast<unsigned char>(row[i]) & 0xC0) != 0x80 ? 1 : 0;
    return At(r, col);
  }
  std::string Text() const {
    std::string s;
    for (int r = 1; r <= rows_; ++r) s += Row(r) + "\n";
    return s;
  }

 private:
  void Clear() {
    cells_.assign(static_cast<std::size_t>(rows_), std::vector<Cell>(static_cast<std::size_t>(cols_)));
    row_ = col_ = 0;
  }
  void Byte(unsigned char c) {
    if (state_ == kEscape) {
      if (c == '[') {
        state_ = kCsi;
        params_.clear();
      } else {
        unknown_.push_back(std::string("ESC ") + static_cast<char>(c));
        state_ = kText;
      }
      return;
    }
    if (state_ == kCsi) {
      if ((c >= '0' && c <= '9') || c == ';' || c == '?') {
        params_ += static_cast<char>(c);
        return;
      }
      Csi(static_cast<char>(c));
      state_ = kText;
      return;
    }
    if (c == 0x1B) {
      state_ = kEscape;
    } else if (c == '\r') {
      col_ = 0;
    } else if (c == '\n') {
      if (alternate_) ++line_feeds_;
      if (row_ == rows_ - 1) {
        if (alternate_) ++scrolls_;
        Scroll();
      } else {
        ++row_;
      }
    } else if (c == '\b') {
      if (col_ > 0) --col_;
    } else if (c >= 0x20) {
      Put(c);
    }
  }
  void Put(unsigned char c) {
    if ((c & 0xC0) == 0x80) {  // a UTF-8 continuation: part of the last character
      if (col_ > 0)
        cells_[static_cast<std::size_t>(row_)][static_cast<std::size_t>(col_ - 1)].ch += static_cast<char>(c);
      return;
    }
    if (col_ >= cols_) {  // auto-wrap
      if (alternate_) ++wraps_;
      col_ = 0;
      if (row_ == rows_ - 1) {
        if (alternate_) ++scrolls_;
        Scroll();
      } else {
        ++row_;
      }
    }
    Cell& cell = cells_[static_cast<std::size_t>(row_)][static_cast<std::size_t>(col_)];
    cell.ch = std::string(1, static_cast<char>(c));
    cell.fg = fg_;
    cell.bg = bg_;
    cell.bold = bold_;
    ++col_;
  }
  void Scroll() {
    cells_.erase(cells_.begin());
    cells_.emplace_back(static_cast<std::size_t>(cols_));
  }
  std::vector<int> Numbers(const std::string& p) const {
    std::vector<int> out;
    std::string cur;
    for (const char ch : p + ";") {
      if (ch == ';') {
        out.push_back(cur.empty() ? 0 : std::stoi(cur));
        cur.clear();
      } else if (ch != '?') {
        cur += ch;
      }
    }
    return out;
  }
  void Csi(char final) {
    const bool priv = !params_.empty() && params_[0] == '?';
    const std::vector<int> n = Numbers(params_);
    if (priv && (final == 'h' || final == 'l') && n.size() == 1 && n[0] == 1049) {
      const bool on = final == 'h';
      if (on != alternate_) (on ? entered_ : left_)++;
      alternate_ = on;
      Clear();  // this emulator keeps no normal screen's contents: a fresh page either way
    } else if (priv && (final == 'h' || final == 'l') && n.size() == 1 && n[0] == 25) {
      // the cursor's visibility: nothing to draw
    } else if (!priv && final == 'H') {
      const int r = n.size() >= 1 && n[0] > 0 ? n[0] : 1;
      const int c = n.size() >= 2 && n[1] > 0 ? n[1] : 1;
      row_ = std::min(r, rows_) - 1;
      col_ = std::min(c, cols_) - 1;
    } else if (!priv && final == 'K' && n.size() == 1 && n[0] == 0) {
      for (int c = col_; c < cols_; ++c)
        cells_[static_cast<std::size_t>(row_)][static_cast<std::size_t>(c)] = Cell{};
    } else if (!priv && final == 'J' && n.size() == 1 && n[0] == 2) {
      for (auto& line : cells_) line.assign(static_cast<std::size_t>(cols_), Cell{});
    } else if (!priv && final == 'm') {
      for (const int p : n) {
        if (p == 0) {
          fg_ = bg_ = 0;
          bold_ = false;
        } else if (p == 1) {
          bold_ = true;
        } else if (p == 2) {
          // dim: drawn as the default colour here
        } else if ((p >= 30 && p <= 37) || (p >= 90 && p <= 97)) {
          fg_ = p;
        } else if (p >= 40 && p <= 47) {
          bg_ = p;
        } else {
          unknown_.push_back("SGR " + std::to_string(p));
        }
      }
    } else if (!priv && final == 'r') {
      ++scroll_regions_;
    } else {
      unknown_.push_back("CSI " + params_ + final);
    }
  }

  enum State { kText, kEscape, kCsi };
  State state_{kText};
  std::string params_;
  int cols_{0}, rows_{0}, row_{0}, col_{0};
  int fg_{0}, bg_{0};
  bool bold_{false};
  bool alternate_{false};
  int entered_{0}, left_{0}, scrolls_{0}, wraps_{0}, line_feeds_{0}, scroll_regions_{0};
  std::vector<std::string> unknown_;
  std::vector<std::vector<Cell>> cells_;
};

}  // namespace slb::protocol::testing
