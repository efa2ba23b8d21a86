// The experimenter's fixed screen: what it shows (ScreenModel) and its drawing as ANSI escape
// sequences (RenderScreen), a pure function of the model and the terminal's size.
//
// The frame is drawn with absolute cursor positioning only: each row is "ESC[r;1H" + its text +
// "ESC[K" (erase to the end of the line), the text clipped to cols - 1 characters, so no row ever
// wraps, no line feed is written and the terminal never scrolls (no scroll region is set). The
// cursor ends on the prompt row after the typed input. Colours are SGR codes: the state banner
// on a coloured background, each stream's rate green at >= 80 % of its nominal rate, red below.
//
// Layout (rows x cols, at least 80 x 24):
//   1      the state banner, the trial number and the progress
//   2-4    the trial, its equipment, the countdown / elapsed time / rest
//   5      a rule
//   6-13   one row per stream (rate and nominal) | belt, button, arms, controller, CoM-SUP, plates
//   14     the trial list as a strip (under 120 columns; from 120 a column on the right instead)
//   15..   the messages (the fault text first while the state is FAULT), wrapped, the latest last
//   rows-2, rows-1: the question;  rows: "> " and what is typed
#pragma once

#include <string>
#include <vector>

#include "lab/trial_executor.h"

namespace slb::protocol {

enum class ScreenState { kReady, kCountdown, kRunning, kStopping, kRest, kFault };
/// "READY", "COUNTDOWN", "RUNNING", "STOPPING", "REST", "FAULT".
const char* ScreenStateName(ScreenState s);

/// One trial of the protocol in the trial list.
struct ScreenTrial {
  std::string label;  // "frontal_bow NoComp 2/5"
  char mark{'.'};     // '.' pending, '+' completed, 's' skipped, '!' faulted or aborted, '>' the trial shown
};

struct ScreenModel {
  ScreenState state{ScreenState::kReady};
  std::string heading;    // "trial 3 of 30, attempt 1   (2 of 30 done)"
  std::string trial;      // "frontal_bow / NoComp / repetition 2 of 5"
  std::string equipment;  // "NoComp: backpack on, arms held still"
  std::string detail;     // "t 2.3 / 7.5 s", "starting in 3 s", "rest 12 s ..."
  bool have_live{false};  // `live` is of the running (or last) trial
  lab::LiveStatus live;
  std::vector<ScreenTrial> trials;
  std::string fault;                  // the last fault's text (shown first while state is kFault)
  std::vector<std::string> messages;  // the log, oldest first
  std::string question;               // the prompt's question; empty: no prompt
  std::string input;                  // typed at the prompt
};

/// The whole frame for a terminal of `cols` x `rows` (>= 80 x 24).
std::string RenderScreen(const ScreenModel& m, int cols, int rows);

/// `text` broken at spaces into lines of at most `width` characters (a longer word is cut).
std::vector<std::string> WrapText(const std::string& text, int width);

}  // namespace slb::protocol
