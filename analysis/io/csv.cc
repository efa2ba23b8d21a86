#include "analysis/io/csv.h"

#include <algorithm>
#include <charconv>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/file_write.h"
#include "common/text.h"

namespace slb::analysis {

namespace {

std::string Where(const std::string& source, int line) { return source + ":" + std::to_string(line); }
// "file:line:column" with the 1-based column number.
std::string Where(const std::string& source, int line, int column) {
  return Where(source, line) + ":" + std::to_string(column);
}

// Splits the text into records of fields. Quoted fields may hold commas, quotes ("") and line
// breaks; `record_lines` gets the line on which each record starts.
void SplitRecords(const std::string& text, const std::string& source, char separator,
                  std::vector<std::vector<std::string>>* records, std::vector<int>* record_lines) {
  size_t i = 0;
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;
  int line = 1;
  std::vector<std::string> fields;
  std::string field;
  bool quoted_field = false;  // the current field was quoted (do not trim its content)
  bool any_char = false;      // the current record has any character
  int record_line = 1;
  auto end_field = [&] {
    fields.push_back(quoted_field ? field : Trim(field));
    field.clear();
    quoted_field = false;
  };
  auto end_record = [&] {
    end_field();
    const bool blank = fields.size() == 1 && fields[0].empty() && !any_char;
    if (!blank) {
      records->push_back(std::move(fields));
      record_lines->push_back(record_line);
    }
    fields.clear();
    any_char = false;
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '"' && Trim(field).empty() && !quoted_field) {
      // Quoted field: read up to the closing quote.
      const int start_line = line;
      field.clear();
      quoted_field = true;
      any_char = true;
      ++i;
      bool closed = false;
      while (i < text.size()) {
        if (text[i] == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            field.push_back('"');
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        if (text[i] == '\n') ++line;
        field.push_back(text[i++]);
      }
      if (!closed)
        throw Error(Where(source, start_line, static_cast<int>(fields.size()) + 1) + ": unterminated quoted field");
      // Only spaces may follow the closing quote before the separator.
      while (i < text.size() && text[i] != separator && (text[i] == ' ' || text[i] == '\t')) ++i;
      if (i < text.size() && text[i] != separator && text[i] != '\n' && text[i] != '\r')
        throw Error(Where(source, line, static_cast<int>(fields.size()) + 1) + ": unexpected text after a closing quote");
      continue;
    }
    if (c == separator) {
      end_field();
      any_char = true;
      ++i;
    } else if (c == '\r' || c == '\n') {
      end_record();
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      ++i;
      ++line;
      record_line = line;
    } else {
      if (quoted_field) throw Error(Where(source, line, static_cast<int>(fields.size()) + 1) + ": unexpected text after a closing quote");
      if (c != ' ' && c != '\t') any_char = true;
      field.push_back(c);
      ++i;
    }
  }
  if (any_char || !field.empty() || !fields.empty()) end_record();
}

// A cell a person meant as a number that the C locale does not read: a decimal comma ("1,5",
// "-0,25", "1.234,5"), or NaN / Inf / NA in any spelling.
enum class CellLook { kNumber, kMissing, kNumberLike, kText };

bool IsDecimalComma(const std::string& cell) {
  std::size_t i = 0;
  if (i < cell.size() && (cell[i] == '+' || cell[i] == '-')) ++i;
  bool digits = false, comma = false, after = false;
  for (; i < cell.size(); ++i) {
    const char c = cell[i];
    if (c >= '0' && c <= '9') {
      digits = true;
      if (comma) after = true;
    } else if (c == ',' && !comma) {
      comma = true;
    } else if (c == '.' && !comma) {
      // a thousands separator before the decimal comma
    } else {
      return false;
    }
  }
  return digits && comma && after;
}

bool IsNanOrInf(const std::string& cell) {
  std::string l = Lower(cell);
  if (!l.empty() && (l[0] == '+' || l[0] == '-')) l.erase(0, 1);
  return l == "nan" || l == "inf" || l == "infinity";
}

CellLook Look(const std::string& cell) {
  double v = 0.0;
  if (ParseNumber(cell, &v)) return CellLook::kNumber;
  const std::string l = Lower(cell);
  if (cell.empty() || l == "na" || l == "n/a") return CellLook::kMissing;
  if (IsNanOrInf(cell) || IsDecimalComma(cell)) return CellLook::kNumberLike;
  return CellLook::kText;
}

// What to tell about a cell that is not a number.
std::string NumberHint(const std::string& cell) {
  if (IsDecimalComma(cell)) return " (a decimal comma? numbers are read with a decimal point, e.g. 1.5)";
  if (IsNanOrInf(cell)) return " (NaN and Inf are not data: leave the participant out or give the value)";
  return "";
}

}  // namespace

bool ParseNumber(const std::string& cell, double* value) {
  if (cell.empty()) return false;
  const char* begin = cell.data();
  const char* end = begin + cell.size();
  if (*begin == '+') {  // from_chars rejects a leading '+'; accept it once, before a digit or '.'
    ++begin;
    if (begin == end || *begin == '-' || *begin == '+') return false;
  }
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

std::string FormatNumber(double value) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  SLB_DEMAND(ec == std::errc(), "to_chars buffer too small");
  return std::string(buf, ptr);
}

CsvTable CsvTable::Parse(const std::string& text, const std::string& source, char separator) {
  CsvTable t;
  t.source_ = source;
  std::vector<std::vector<std::string>> records;
  std::vector<int> lines;
  SplitRecords(text, source, separator, &records, &lines);
  if (records.empty()) throw Error(source + ": empty file (expected a header row of column names)");
  t.names_ = records[0];
  std::set<std::string> seen;
  for (size_t c = 0; c < t.names_.size(); ++c) {
    const std::string& name = t.names_[c];
    const int col = static_cast<int>(c) + 1;
    if (name.empty()) throw Error(Where(source, lines[0], col) + ": header column " + std::to_string(col) + " has no name");
    if (!seen.insert(name).second) throw Error(Where(source, lines[0], col) + ": duplicate column name '" + name + "'");
  }
  for (size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != t.names_.size())
      throw Error(Where(source, lines[r], static_cast<int>(std::min(records[r].size(), t.names_.size())) + 1) +
                  ": row has " + std::to_string(records[r].size()) +
                  " fields but the header has " + std::to_string(t.names_.size()) +
                  " (ragged row; every row needs one cell per column)");
    t.rows_.push_back(std::move(records[r]));
    t.lines_.push_back(lines[r]);
  }
  return t;
}

namespace {

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

CsvTable CsvTable::Read(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  return Parse(text, path, SeparatorFromHeader(text));
}

CsvTable CsvTable::Read(const std::string& path, char separator) {
  return Parse(ReadWholeFile(path), path, separator);
}

char SeparatorFromHeader(const std::string& text) {
  std::size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int tabs = 0, semicolons = 0, commas = 0;
  bool quoted = false;
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      quoted = !quoted;  // "" inside a quoted name toggles twice
    } else if (quoted) {
      continue;
    } else if (c == '\n' || c == '\r') {
      break;
    } else if (c == '\t') {
      ++tabs;
    } else if (c == ';') {
      ++semicolons;
    } else if (c == ',') {
      ++commas;
    }
  }
  if (tabs > 0 && tabs >= semicolons && tabs >= commas) return '\t';
  if (semicolons > 0 && semicolons >= commas) return ';';
  return ',';
}

int CsvTable::ColumnIndex(const std::string& name) const {
  for (int c = 0; c < num_columns(); ++c)
    if (names_[c] == name) return c;
  std::string list;
  for (const auto& n : names_) list += (list.empty() ? "" : ", ") + n;
  throw Error(source_ + ": no column named '" + name + "' (columns: " + list + ")");
}

void CsvTable::RequireRows(int min_rows, const std::string& purpose) const {
  if (num_rows() < min_rows)
    throw Error(source_ + ": " + std::to_string(num_rows()) + " data row" + (num_rows() == 1 ? "" : "s") +
                " after the header; " + purpose + " needs at least " + std::to_string(min_rows));
}

bool CsvTable::HasColumn(const std::string& name) const {
  for (const auto& n : names_)
    if (n == name) return true;
  return false;
}

CsvTable::Kind CsvTable::ColumnKind(int column) const {
  SLB_DEMAND(column >= 0 && column < num_columns(), "column index out of range");
  if (rows_.empty()) return Kind::kNumbers;
  int numbers = 0, number_like = 0, text = 0;
  for (const auto& row : rows_) {
    switch (Look(row[column])) {
      case CellLook::kNumber: ++numbers; break;
      case CellLook::kNumberLike: ++number_like; break;
      case CellLook::kText: ++text; break;
      case CellLook::kMissing: break;
    }
  }
  if (numbers == num_rows()) return Kind::kNumbers;
  if (text > 0 && numbers == 0 && number_like == 0) return Kind::kLabels;
  return Kind::kBadNumbers;
}

std::vector<int> CsvTable::DataColumns(const std::vector<std::string>& names, std::vector<std::string>* skipped) const {
  std::vector<int> cols;
  if (!names.empty()) {
    for (const auto& n : names) cols.push_back(ColumnIndex(n));
    return cols;
  }
  for (int c = 0; c < num_columns(); ++c) {
    if (ColumnKind(c) == Kind::kLabels) {
      if (skipped != nullptr) skipped->push_back(names_[c]);
    } else {
      cols.push_back(c);
    }
  }
  if (cols.empty()) throw Error(source_ + ": no numeric column (every column holds text labels)");
  return cols;
}

std::string CsvTable::DescribeColumns(const std::vector<int>& used, const std::vector<std::string>& skipped) const {
  std::string out = source_ + ": columns used:";
  for (std::size_t i = 0; i < used.size(); ++i) out += (i ? ", " : " ") + names_[used[i]];
  if (!skipped.empty()) {
    out += "; label column" + std::string(skipped.size() > 1 ? "s" : "") + " skipped:";
    for (std::size_t i = 0; i < skipped.size(); ++i) out += (i ? ", " : " ") + skipped[i];
  }
  return out;
}

bool CsvTable::IsNumeric(int column) const {
  double v;
  for (const auto& row : rows_)
    if (!ParseNumber(row[column], &v)) return false;
  return true;
}

bool CsvTable::IsText(int column) const {
  double v;
  for (const auto& row : rows_)
    if (ParseNumber(row[column], &v)) return false;
  return true;
}

std::vector<double> CsvTable::Numeric(int column) const {
  SLB_DEMAND(column >= 0 && column < num_columns(), "column index out of range");
  std::vector<double> out(rows_.size());
  for (size_t r = 0; r < rows_.size(); ++r) {
    const std::string& cell = rows_[r][column];
    if (cell.empty())
      throw Error(Where(source_, lines_[r], column + 1) + ": column '" + names_[column] +
                  "': empty cell (columns must have equal length; missing values are not supported)");
    if (!ParseNumber(cell, &out[r]))
      throw Error(Where(source_, lines_[r], column + 1) + ": column '" + names_[column] + "': '" + cell +
                  "' is not a finite number" + NumberHint(cell));
  }
  return out;
}

DelimitedWriter::DelimitedWriter(std::vector<std::string> names, Delimited format, bool header_row)
    : names_(std::move(names)), format_(format), header_row_(header_row) {}

void DelimitedWriter::AddNumeric(const std::vector<double>& values) {
  std::vector<std::string> text(values.size());
  for (size_t i = 0; i < values.size(); ++i) text[i] = FormatNumber(values[i]);
  AddText(std::move(text));
}

void DelimitedWriter::AddText(std::vector<std::string> values) {
  SLB_DEMAND(rows_ == 0, "columns added to a table built by rows");
  SLB_DEMAND(columns_.size() < names_.size(), "more columns added than names given");
  SLB_DEMAND(columns_.empty() || values.size() == columns_[0].size(), "table columns of unequal length");
  columns_.push_back(std::move(values));
}

namespace {

// Appends one cell by the rule of `format` (csv.h); `row` (0 = the header) and `name` for messages.
void AppendCell(Delimited format, const std::string& cell, size_t row, const std::string& name,
                std::string* out) {
  if (format == Delimited::kTsv) {
    if (cell.find_first_of("\t\r\n") != std::string::npos) {
      throw Error("TSV " + (row == 0 ? std::string("header") : "row " + std::to_string(row)) + ", column '" +
                  name + "': '" + Escaped(cell) + "' holds a tab or a line break, which TSV cannot hold");
    }
    *out += cell;
    return;
  }
  if (cell.find_first_of(",\"\r\n") == std::string::npos && Trim(cell) == cell) {
    *out += cell;
    return;
  }
  *out += '"';
  for (char c : cell) {
    if (c == '"') *out += '"';
    *out += c;
  }
  *out += '"';
}

// One row of cells, `row` (0 = the header) for messages.
template <class CellOf>
void AppendRow(Delimited format, const std::vector<std::string>& names, size_t row, CellOf cell_of,
               std::string* out) {
  const char separator = format == Delimited::kTsv ? '\t' : ',';
  for (size_t c = 0; c < names.size(); ++c) {
    if (c) *out += separator;
    AppendCell(format, cell_of(c), row, names[c], out);
  }
  *out += '\n';
}

}  // namespace

void DelimitedWriter::AddRow(const std::vector<std::string>& cells) {
  SLB_DEMAND(cells.size() == names_.size(), "a table row's width differs from its names");
  SLB_DEMAND(columns_.empty(), "rows added to a table built by columns");
  std::string row;  // whole or not at all: a refused cell leaves the table as it was
  AppendRow(format_, names_, rows_ + 1, [&](size_t c) -> const std::string& { return cells[c]; }, &row);
  rows_text_ += row;
  ++rows_;
}

std::string DelimitedWriter::ToString() const {
  SLB_DEMAND(columns_.empty() || columns_.size() == names_.size(), "table writer: not every column was added");
  std::string out;
  if (header_row_) AppendRow(format_, names_, 0, [&](size_t c) -> const std::string& { return names_[c]; }, &out);
  if (columns_.empty()) return out + rows_text_;
  for (size_t r = 0; r < columns_[0].size(); ++r) {
    AppendRow(format_, names_, r + 1, [&](size_t c) -> const std::string& { return columns_[c][r]; }, &out);
  }
  return out;
}

void DelimitedWriter::WriteTo(const std::filesystem::path& path) const { WriteFile(path, ToString()); }

}  // namespace slb::analysis
