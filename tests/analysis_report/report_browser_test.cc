// The report page as a browser shows it: index.html of a small synthetic study rendered by
// headless Chromium (Debian's `chromium`, installed by scripts/setup) in windows 1280 and 600 px wide.
//  - the screenshot (of the probe copy, which looks the same) is a PNG of the window's size with
//    content (not a blank page);
//  - nothing overflows horizontally: on a copy of the page with a probe script (the report itself
//    has no scripts), the document's scrollWidth and every element's right edge are <= the width,
//    and the viewport is the window (the page declares a device-width viewport);
//  - no number is broken across lines: every run of digits (with its decimal point) in the page's
//    text lies on one line (a DOM Range over it has its client rectangles on one line).
// Without chromium the test is skipped locally with a message, and fails under CI (CI=true).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/support/test_files.h"
#include "analysis/report/report.h"
#include "tests/analysis_report/report_fixture.h"
#include "tests/support/subprocess.h"

namespace slb::analysis {
namespace {

using testutil::ReadBytes;

std::string Chromium() {
  const slb::testing::CommandResult r = slb::testing::RunCommand("command -v chromium");
  if (r.exit_code != 0) return "";
  return r.out.substr(0, r.out.find('\n'));
}

std::string Headless(const std::string& chromium, const std::filesystem::path& profile) {
  // As root (CI) Chromium needs --no-sandbox; the profile folder keeps it off $HOME.
  return chromium +
         " --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run"
         " --disable-extensions --disable-background-networking --disable-component-update"
         " --user-data-dir='" +
         profile.string() + "' --window-size=600,900 ";
}

std::uint32_t BigEndian(const std::string& s, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 3]));
}

// The page at `width` px: what the probe measured (its scroll width, the window's width, the
// rightmost element edge, the images, the numbers broken across lines) and the screenshot.
struct Rendered {
  int scroll_width{-1}, inner_width{-1}, right{-1}, images{-1}, broken{-1};
  std::string broken_examples;
  std::string widest;  // the element reaching furthest right, and the start of its text
  std::string png;
};

Rendered Render(const std::string& chromium, const std::filesystem::path& dir, const std::string& html,
                int width) {
  // The probe: after load, the widths the page needs and every number (a run of digits with its
  // decimal point) whose text lies on more than one line, written into the DOM --dump-dom prints.
  std::string probe = html;
  const std::size_t end = probe.rfind("</body>");
  EXPECT_NE(end, std::string::npos);
  probe.insert(
      end,
      "<script>window.addEventListener('load', () => { let right = 0, widest = '';"
      " for (const e of document.querySelectorAll('body *')) { const r = e.getBoundingClientRect().right;"
      "  if (r > right) { right = r; widest = e.tagName + ': ' + e.textContent.slice(0, 60); } }"
      " document.body.setAttribute('data-widest', widest.replace(/\\W+/g, ' '));"
      " let broken = 0, examples = [];"
      " const walk = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);"
      " for (let n = walk.nextNode(); n; n = walk.nextNode()) {"
      "  for (const m of n.data.matchAll(/[0-9][0-9.]*[0-9]/g)) {"
      "   const r = document.createRange(); r.setStart(n, m.index); r.setEnd(n, m.index + m[0].length);"
      "   const tops = new Set([...r.getClientRects()].map(q => Math.round(q.top)));"
      "   if (tops.size > 1) { broken++; if (examples.length < 5) examples.push(m[0]); } } }"
      " document.body.setAttribute('data-probe', document.documentElement.scrollWidth + ' ' + "
      "window.innerWidth + ' ' + Math.ceil(right) + ' ' + document.images.length + ' ' + broken);"
      " document.body.setAttribute('data-broken', examples.join('|')); });</script>");
  const auto probe_path = dir / ("probe" + std::to_string(width) + ".html");
  std::ofstream(probe_path) << probe;
  const auto shot = dir / ("report" + std::to_string(width) + ".png");
  const std::string headless = std::regex_replace(
      Headless(chromium, dir / ("profile" + std::to_string(width))), std::regex("--window-size=600,900"),
      "--window-size=" + std::to_string(width) + ",900");
  // One run prints the DOM after load and takes the screenshot (the probe adds nothing visible).
  const slb::testing::CommandResult run =
      slb::testing::RunCommand(headless + "--virtual-time-budget=5000 --screenshot='" + shot.string() +
                               "' --dump-dom 'file://" + probe_path.string() + "'");
  EXPECT_EQ(run.exit_code, 0) << run.out.substr(0, 2000);
  Rendered out;
  std::smatch m;
  if (std::regex_search(run.out, m, std::regex("data-probe=\"(\\d+) (\\d+) (\\d+) (\\d+) (\\d+)\""))) {
    out.scroll_width = std::stoi(m[1]);
    out.inner_width = std::stoi(m[2]);
    out.right = std::stoi(m[3]);
    out.images = std::stoi(m[4]);
    out.broken = std::stoi(m[5]);
  } else {
    ADD_FAILURE() << "the probe did not run: " << run.out.substr(0, 400);
  }
  if (std::regex_search(run.out, m, std::regex("data-broken=\"([^\"]*)\""))) out.broken_examples = m[1];
  if (std::regex_search(run.out, m, std::regex("data-widest=\"([^\"]*)\""))) out.widest = m[1];
  out.png = ReadBytes(shot);
  return out;
}

// Issue 25 item 8: at 1280 and at 600 px, nothing overflows and no number is broken across lines
// (V = 21 drawn as "2|1" and p = 0.03125 as "0.0312|5" before: overflow-wrap:anywhere on cells).
TEST(ReportBrowserTest, RendersAt1280And600PixelsWithoutOverflowOrBrokenNumbers) {
  const std::string chromium = Chromium();
  if (chromium.empty()) {
    if (std::getenv("CI") != nullptr)
      FAIL() << "chromium is not installed (scripts/setup installs Debian's chromium)";
    GTEST_SKIP()
        << "chromium is not installed: run scripts/setup (Debian package chromium); CI runs this test";
  }
  slb::testing::ScratchDir dir;
  const std::string db = (dir.path() / "study.db").string();
  slb::testing::WriteSmallStudy(db, 3, 60, 1);
  ReportRequest request;
  request.db_path = db;
  request.out_dir = dir.path() / "report";
  GenerateReport(request);
  const std::string html = ReadBytes(request.out_dir / "index.html");
  ASSERT_NE(html.find("name=\"viewport\" content=\"width=device-width"), std::string::npos);

  for (const int width : {1280, 600}) {
    SCOPED_TRACE(std::to_string(width) + " px");
    const Rendered r = Render(chromium, dir.path(), html, width);
    EXPECT_EQ(r.inner_width, width);
    EXPECT_LE(r.scroll_width, width) << "the page scrolls horizontally";
    EXPECT_LE(r.right, width) << "an element sticks out to the right: " << r.widest;
    EXPECT_EQ(r.images, 3);  // the three figures are images of the page
    EXPECT_EQ(r.broken, 0) << "numbers broken across lines, e.g. " << r.broken_examples;
    const std::string& png = r.png;
    ASSERT_GT(png.size(), 24u);
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(BigEndian(png, 16), static_cast<std::uint32_t>(width));  // IHDR width
    EXPECT_EQ(BigEndian(png, 20), 900u);                               // IHDR height
    // A blank page compresses to ~5 kB; headings, tables and text make it far larger.
    EXPECT_GT(png.size(), 20000u);
  }
}

}  // namespace
}  // namespace slb::analysis
