// Wide CSV tables for the analysis tools: a header row of column names, then one row per record
// (for the statistics: rows = participants, columns = conditions). Cells are kept as text; a
// column is converted to numbers on request, and every error names the place as
// "file:line:column: what" (line 1-based, the header is line 1; column 1-based).
//
// Accepted syntax: comma separators (tabs for TSV: `Read` takes tabs for a .tsv or .tab file),
// optional double-quoted fields ("a,b" and "" for a quote), LF or CRLF line ends, an optional
// UTF-8 byte-order mark, blank lines ignored, spaces around a cell trimmed. Numbers are parsed
// with std::from_chars (C locale, e.g. 12.5, -3e-4); NaN, Inf, empty cells and any other text are
// not numbers.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace slb::analysis {

class CsvTable {
 public:
  /// Parses CSV text; `source` names the file (or "<stdin>") in error messages. Throws slb::Error
  /// for an empty input, a header without columns, an empty or duplicate column name, an
  /// unterminated quote, or a row whose number of fields differs from the header's (ragged).
  static CsvTable Parse(const std::string& text, const std::string& source, char separator = ',');
  /// Reads and parses a file, whatever its extension, with the separator its header uses
  /// (SeparatorFromHeader); throws slb::Error if it cannot be opened.
  static CsvTable Read(const std::string& path);
  static CsvTable Read(const std::string& path, char separator);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& names() const { return names_; }
  int num_columns() const { return static_cast<int>(names_.size()); }
  int num_rows() const { return static_cast<int>(rows_.size()); }

  /// Index of the column called `name`; throws slb::Error listing the available columns if absent.
  int ColumnIndex(const std::string& name) const;
  bool HasColumn(const std::string& name) const;
  /// Throws slb::Error "file: N data rows after the header; <purpose> needs at least M" when the
  /// table has fewer than `min_rows` data rows.
  void RequireRows(int min_rows, const std::string& purpose) const;
  /// Raw text of cell (row, column), rows 0-based after the header.
  const std::string& Cell(int row, int column) const { return rows_[row][column]; }
  /// 1-based line number of data row `row` in the source.
  int LineOf(int row) const { return lines_[row]; }

  /// What a column holds, for choosing the columns to analyse (DataColumns):
  ///  kNumbers     every cell is a finite number;
  ///  kLabels      text in which no cell looks like a number (an id column such as "participant");
  ///               empty cells allowed;
  ///  kBadNumbers  a data column that cannot be used as it is: NaN or Inf, decimal commas ("1,5"),
  ///               empty or NA cells, numbers mixed with text, or no value at all.
  enum class Kind { kNumbers, kLabels, kBadNumbers };
  Kind ColumnKind(int column) const;

  /// The columns to analyse: `names` (each must exist), or else every column but the label
  /// columns. Never drops a data column silently: a kBadNumbers column is kept, so converting it
  /// (Numeric) names its first bad cell. `skipped` (optional) receives the label columns left out.
  std::vector<int> DataColumns(const std::vector<std::string>& names, std::vector<std::string>* skipped = nullptr) const;
  /// "columns used: a, b, c; label columns skipped: participant" for the columns of DataColumns.
  std::string DescribeColumns(const std::vector<int>& used, const std::vector<std::string>& skipped) const;

  /// True when every cell of the column parses as a finite number.
  bool IsNumeric(int column) const;
  /// True when no cell of the column parses as a finite number (a label column).
  bool IsText(int column) const;
  /// The column as numbers; throws slb::Error naming file, line and column at the first cell that
  /// is empty or not a finite number (with a hint for NaN / Inf and for decimal commas).
  std::vector<double> Numeric(int column) const;
  std::vector<double> Numeric(const std::string& name) const { return Numeric(ColumnIndex(name)); }

 private:
  std::string source_;
  std::vector<std::string> names_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

/// The field separator of delimited text, found from its header line (after a UTF-8 BOM; quoted
/// names ignored): of tab, semicolon and comma, the one the header holds most often; on a tie the
/// earlier of those three (a tab is never part of a column name; a semicolon file's names may
/// hold commas). A header with none of them is one column: a comma.
char SeparatorFromHeader(const std::string& text);

/// Parses a whole cell as a finite double (leading/trailing spaces already trimmed); false if not.
bool ParseNumber(const std::string& cell, double* value);

/// Formats a double with the shortest text that reads back to the same value (std::to_chars).
std::string FormatNumber(double value);

/// The two delimited formats the toolkit writes, each with its rule for a cell:
///  kCsv  RFC 4180: a cell holding a comma, a double quote, a CR or an LF, or with spaces at either
///        end (CsvTable trims them), is quoted, its quotes doubled ("a ""b"", c").
///  kTsv  IANA text/tab-separated-values, as BIDS uses it: there is no quoting, so a cell holding a
///        tab, a CR or an LF cannot be written and is an slb::Error naming its row and column.
enum class Delimited { kCsv, kTsv };

/// The one delimited-table writer: a header row of the column names (unless `header_row` is
/// false: BIDS _motion.tsv has none), then the rows, LF line ends. Cells are added a row at a time
/// (AddRow) or a column at a time (AddNumeric, AddText: columns in the order of the names, all of
/// one length), not both in one table.
class DelimitedWriter {
 public:
  explicit DelimitedWriter(std::vector<std::string> names, Delimited format = Delimited::kCsv,
                           bool header_row = true);
  /// Adds the next column; numbers as FormatNumber writes them.
  void AddNumeric(const std::vector<double>& values);
  void AddText(std::vector<std::string> values);
  /// Adds a row of one cell per name (written at once: a TSV cell that cannot be written throws here).
  void AddRow(const std::vector<std::string>& cells);
  /// The table's text; throws slb::Error for a TSV cell that cannot be written.
  std::string ToString() const;
  /// ToString() as the whole content of `path` (common/file_write.h).
  void WriteTo(const std::filesystem::path& path) const;

 private:
  std::vector<std::string> names_;
  Delimited format_;
  bool header_row_;
  std::vector<std::vector<std::string>> columns_;  // a table built by columns
  std::string rows_text_;                          // the rows of a table built by rows
  std::size_t rows_{0};
};

}  // namespace slb::analysis
