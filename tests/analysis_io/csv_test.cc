// Tests of analysis/io/csv: parsing, numeric conversion, the "file:line:column: what" errors and a
// write -> read round trip that must reproduce every double exactly.
#include "tests/support/test_files.h"
#include "analysis/io/csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "common/error.h"

namespace slb::analysis {
namespace {

using testutil::ErrorOf;

// The message of the slb::Error thrown by f, or "" when none is thrown.
TEST(CsvTest, ParsesHeaderAndNumbers) {
  const CsvTable t = CsvTable::Parse("c1,c2,c3\n12.1,14.3,15.2\n10.4, 11.9 ,-1e-3\n", "ref.csv");
  EXPECT_EQ(t.num_columns(), 3);
  EXPECT_EQ(t.num_rows(), 2);
  EXPECT_EQ(t.names()[2], "c3");
  EXPECT_EQ(t.ColumnIndex("c2"), 1);
  EXPECT_TRUE(t.HasColumn("c1"));
  EXPECT_FALSE(t.HasColumn("c4"));
  const std::vector<double> c2 = t.Numeric("c2");
  EXPECT_EQ(c2, (std::vector<double>{14.3, 11.9}));
  EXPECT_EQ(t.Numeric(2)[1], -1e-3);
  EXPECT_EQ(t.LineOf(1), 3);
}

TEST(CsvTest, AcceptsQuotesCrlfBomAndBlankLines) {
  const CsvTable t = CsvTable::Parse("\xEF\xBB\xBF\"name, with comma\",x\r\n\r\n\"a \"\"b\"\"\",+2.5\r\n\n", "q.csv");
  EXPECT_EQ(t.names()[0], "name, with comma");
  ASSERT_EQ(t.num_rows(), 1);
  EXPECT_EQ(t.Cell(0, 0), "a \"b\"");
  EXPECT_EQ(t.Numeric("x")[0], 2.5);
  EXPECT_TRUE(t.IsText(0));
  EXPECT_TRUE(t.IsNumeric(1));
  EXPECT_EQ(t.LineOf(0), 3);
}

TEST(CsvTest, NonNumericCellNamesFileLineAndColumn) {
  const CsvTable t = CsvTable::Parse("a,b\n1,2\n3,abc\n", "data.csv");
  EXPECT_EQ(t.Numeric("a"), (std::vector<double>{1, 3}));
  const std::string msg = ErrorOf([&] { t.Numeric("b"); });
  EXPECT_EQ(msg.rfind("data.csv:3:2: column 'b': 'abc' is not a finite number", 0), 0u) << msg;
  for (const char* bad : {"nan", "inf", "-inf", "1.5.2", "0x10", "1e999", "+-1", "--1", "1,0"}) {
    double v;
    EXPECT_FALSE(ParseNumber(bad, &v)) << bad;
  }
  double v = 0;
  EXPECT_TRUE(ParseNumber("-.5", &v));
  EXPECT_EQ(v, -0.5);
}

TEST(CsvTest, ColumnKindsSeparateLabelsFromDataThatCannotBeUsed) {
  const CsvTable t = CsvTable::Parse(
      "id,a,nan,comma,gap,mixed,note,none\n"
      "P1,1,NaN,\"1,5\",1,2,first,\n"
      "P2,2,nan,\"2,25\",,x,,NA\n"
      "P3,3,-Inf,\"1.234,5\",3,4,third,\n",
      "k.csv");
  using K = CsvTable::Kind;
  EXPECT_EQ(t.ColumnKind(0), K::kLabels);
  EXPECT_EQ(t.ColumnKind(1), K::kNumbers);
  EXPECT_EQ(t.ColumnKind(2), K::kBadNumbers);  // NaN / Inf: meant as numbers
  EXPECT_EQ(t.ColumnKind(3), K::kBadNumbers);  // decimal commas
  EXPECT_EQ(t.ColumnKind(4), K::kBadNumbers);  // a missing value
  EXPECT_EQ(t.ColumnKind(5), K::kBadNumbers);  // numbers and text
  EXPECT_EQ(t.ColumnKind(6), K::kLabels);      // text with an empty cell
  EXPECT_EQ(t.ColumnKind(7), K::kBadNumbers);  // no value at all
  std::vector<std::string> skipped;
  const std::vector<int> used = t.DataColumns({}, &skipped);
  EXPECT_EQ(used, (std::vector<int>{1, 2, 3, 4, 5, 7}));
  EXPECT_EQ(skipped, (std::vector<std::string>{"id", "note"}));
  EXPECT_EQ(t.DescribeColumns(used, skipped),
            "k.csv: columns used: a, nan, comma, gap, mixed, none; label columns skipped: id, note");
  EXPECT_EQ(ErrorOf([&] { t.Numeric("nan"); }),
            "k.csv:2:3: column 'nan': 'NaN' is not a finite number (NaN and Inf are not data: leave the participant "
            "out or give the value)");
  EXPECT_EQ(ErrorOf([&] { t.Numeric("comma"); }),
            "k.csv:2:4: column 'comma': '1,5' is not a finite number (a decimal comma? numbers are read with a "
            "decimal point, e.g. 1.5)");
  EXPECT_EQ(t.DataColumns({"a", "id"}), (std::vector<int>{1, 0}));  // named columns: as asked
  EXPECT_THROW(CsvTable::Parse("id\nP1\n", "l.csv").DataColumns({}), Error);  // nothing to analyse
}

TEST(CsvTest, EmptyCellIsAnError) {
  const CsvTable t = CsvTable::Parse("a,b\n1,2\n3,\n", "gap.csv");
  const std::string msg = ErrorOf([&] { t.Numeric("b"); });
  EXPECT_EQ(msg.rfind("gap.csv:3:2: column 'b': empty cell", 0), 0u) << msg;
}

TEST(CsvTest, RaggedRowNamesLineAndColumn) {
  std::string msg = ErrorOf([] { CsvTable::Parse("a,b,c\n1,2,3\n4,5\n", "r.csv"); });
  EXPECT_EQ(msg.rfind("r.csv:3:3: row has 2 fields but the header has 3", 0), 0u) << msg;
  msg = ErrorOf([] { CsvTable::Parse("a,b\n1,2,3\n", "r.csv"); });
  EXPECT_EQ(msg.rfind("r.csv:2:3: row has 3 fields but the header has 2", 0), 0u) << msg;
}

TEST(CsvTest, HeaderProblems) {
  EXPECT_NE(ErrorOf([] { CsvTable::Parse("", "e.csv"); }).find("e.csv: empty file"), std::string::npos);
  EXPECT_NE(ErrorOf([] { CsvTable::Parse("\n\n", "e.csv"); }).find("empty file"), std::string::npos);
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,,c\n", "h.csv"); }).rfind("h.csv:1:2: header column 2 has no name", 0), 0u);
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,b,a\n", "h.csv"); }).rfind("h.csv:1:3: duplicate column name 'a'", 0), 0u);
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,\"b\n1,2\n", "h.csv"); }).rfind("h.csv:1:2: unterminated", 0), 0u);
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,\"b\"x\n", "h.csv"); }).rfind("h.csv:1:2: unexpected text", 0), 0u);
}

TEST(CsvTest, MissingColumnListsTheColumns) {
  const CsvTable t = CsvTable::Parse("c1,c2\n1,2\n", "m.csv");
  const std::string msg = ErrorOf([&] { t.ColumnIndex("c3"); });
  EXPECT_EQ(msg, "m.csv: no column named 'c3' (columns: c1, c2)");
}

TEST(CsvTest, TooFewRows) {
  const CsvTable t = CsvTable::Parse("c1,c2\n1,2\n2,3\n", "few.csv");
  EXPECT_NO_THROW(t.RequireRows(2, "x"));
  const std::string msg = ErrorOf([&] { t.RequireRows(3, "the Shapiro-Wilk test"); });
  EXPECT_EQ(msg, "few.csv: 2 data rows after the header; the Shapiro-Wilk test needs at least 3");
}

TEST(CsvTest, ReadsFilesAndReportsUnopenable) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "slb_csv_test_read.csv";
  {
    std::ofstream out(path);
    out << "x,y\n1,2\n";
  }
  const CsvTable t = CsvTable::Read(path.string());
  EXPECT_EQ(t.source(), path.string());
  EXPECT_EQ(t.Numeric("y")[0], 2.0);
  std::filesystem::remove(path);
  EXPECT_NE(ErrorOf([&] { CsvTable::Read(path.string()); }).find("cannot open"), std::string::npos);
}

TEST(CsvTest, WriterRoundTripsDoublesExactly) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  std::vector<double> x(200), y(200);
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = u(rng);
    y[i] = std::ldexp(u(rng), -60);  // tiny values need the exponent form
  }
  x[0] = 0.1 + 0.2;
  DelimitedWriter w({"label", "x", "y,odd"});
  std::vector<std::string> labels(x.size(), "a \"q\", b");
  w.AddText(labels);
  w.AddNumeric(x);
  w.AddNumeric(y);
  const CsvTable t = CsvTable::Parse(w.ToString(), "<mem>");
  EXPECT_EQ(t.names()[2], "y,odd");
  EXPECT_EQ(t.Cell(5, 0), labels[5]);
  EXPECT_EQ(t.Numeric(1), x);  // bit-exact
  EXPECT_EQ(t.Numeric(2), y);
  EXPECT_EQ(FormatNumber(0.1), "0.1");
}

TEST(CsvTest, TheWriterQuotesCsvByRfc4180AndRefusesWhatTsvCannotHold) {
  DelimitedWriter csv({"id", "note"});
  csv.AddRow({"P01", "plain"});
  csv.AddRow({"P02", "a \"q\", b"});
  csv.AddRow({"P03", " padded"});
  csv.AddRow({"P04", "two\nlines"});
  EXPECT_EQ(csv.ToString(),
            "id,note\nP01,plain\nP02,\"a \"\"q\"\", b\"\nP03,\" padded\"\nP04,\"two\nlines\"\n");
  // TSV has no quoting: commas and quotes are text, a tab or a line break cannot be written.
  DelimitedWriter tsv({"id", "note"}, Delimited::kTsv);
  tsv.AddRow({"P01", "a, \"b\""});
  EXPECT_EQ(tsv.ToString(), "id\tnote\nP01\ta, \"b\"\n");
  EXPECT_EQ(ErrorOf([&] { tsv.AddRow({"P02", "x\ty"}); }),
            "TSV row 2, column 'note': 'x\\x09y' holds a tab or a line break, which TSV cannot hold");
  EXPECT_EQ(tsv.ToString(), "id\tnote\nP01\ta, \"b\"\n");  // the refused row is not in the table
  // A headerless table (BIDS _motion.tsv), built a column at a time.
  DelimitedWriter motion({"x", "t"}, Delimited::kTsv, /*header_row=*/false);
  motion.AddNumeric({0.5, -1e-7});
  motion.AddText({"0", "0.01"});
  EXPECT_EQ(motion.ToString(), "0.5\t0\n-1e-07\t0.01\n");
}

TEST(CsvTest, TabSeparatedFiles) {
  const CsvTable t = CsvTable::Parse("a b\tc,d\t\"e\tf\"\n1\t2.5\t x \n", "t.tsv", '\t');
  ASSERT_EQ(t.num_columns(), 3);
  EXPECT_EQ(t.names()[0], "a b");
  EXPECT_EQ(t.names()[1], "c,d");  // a comma is text in TSV
  EXPECT_EQ(t.names()[2], "e\tf");
  EXPECT_EQ(t.Numeric(1)[0], 2.5);
  EXPECT_EQ(t.Cell(0, 2), "x");
  EXPECT_NE(ErrorOf([] { CsvTable::Parse("a\tb\n1\n", "r.tsv", '\t'); }).find("r.tsv:2"), std::string::npos);
  // The separator is the header's, not the file name's.
  EXPECT_EQ(SeparatorFromHeader("t\tCOPx[cm]\tCOPy[cm]\r\n0\t1,5\t2\r\n"), '\t');
  EXPECT_EQ(SeparatorFromHeader("\xEF\xBB\xBFt;x;y\n0;1,5;2\n"), ';');
  EXPECT_EQ(SeparatorFromHeader("t,x,y\n0;1;2\n"), ',');
  EXPECT_EQ(SeparatorFromHeader("a b\tc,d\t\"e\tf\"\n"), '\t');   // quoted tab ignored
  EXPECT_EQ(SeparatorFromHeader("\"x, lateral (m)\";y\n"), ';');  // quoted comma ignored
  EXPECT_EQ(SeparatorFromHeader("x (m, lateral);y (m)\n"), ';');  // a tie: semicolon
  EXPECT_EQ(SeparatorFromHeader("only\n1\n"), ',');
  EXPECT_EQ(SeparatorFromHeader(""), ',');
}

}  // namespace
}  // namespace slb::analysis
