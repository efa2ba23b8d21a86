// Reading TOML data and configuration files with errors that name the file, the line and the field.
//
// Quantities are plain numbers; the file declares the unit of each dimension once in a [units]
// table (e.g. `length = "mm"`), and values are converted to SI at load time. A [units] key that is
// not a dimension or a unit of the wrong dimension (refused when the file is loaded, used or not),
// a missing field, a non-numeric value or a non-finite number is an slb::Error whose message reads
// "<file>:<line>: <field path>: <what was expected>". The fields of a format are declared once
// with common/config_fields.h.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/units.h"

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace slb {

class DataFile;

/// A table inside a data file, with its dotted path (for messages). Cheap to copy; valid while the
/// DataFile it came from lives.
class TableView {
 public:
  bool Has(std::string_view key) const;
  std::vector<std::string> Keys() const;
  /// Refuses a key the format does not know (a misspelt field would otherwise be silently
  /// ignored): "file:line: key: unknown field (expected one of ...)".
  void RejectUnknownKeys(std::initializer_list<std::string_view> known) const;

  double Number(std::string_view key) const;
  double NumberOr(std::string_view key, double fallback) const;
  /// A number converted to SI from the unit the file declares for dimension `d`.
  double Quantity(std::string_view key, Dimension d) const;
  double QuantityOr(std::string_view key, Dimension d, double fallback_si) const;
  /// A number that must be > 0 (masses, lengths, rates).
  double PositiveQuantity(std::string_view key, Dimension d) const;
  /// A quantity (SI) that must lie in [lo_si, hi_si]: the physically possible range of the field,
  /// so that a typo (1e9 rad/s, 1e6 kg) is refused, naming the bounds in the file's own unit.
  double QuantityIn(std::string_view key, Dimension d, double lo_si, double hi_si) const;
  /// Every number of Numbers(key, d, expected_size) in [lo_si, hi_si].
  std::vector<double> NumbersIn(std::string_view key, Dimension d, double lo_si, double hi_si,
                                int expected_size = -1) const;
  /// A file path given relative to this file's folder, which it must not leave (no absolute path,
  /// no ".."): data files name data files, never /dev/zero or ~/.ssh.
  std::filesystem::path PathInside(std::string_view key) const;
  std::int64_t Integer(std::string_view key) const;
  std::int64_t IntegerOr(std::string_view key, std::int64_t fallback) const;
  bool Bool(std::string_view key) const;
  bool BoolOr(std::string_view key, bool fallback) const;
  std::string String(std::string_view key) const;
  std::string StringOr(std::string_view key, std::string_view fallback) const;
  /// An array of exactly 3 numbers in dimension `d`, converted to SI.
  Eigen::Vector3d Vector3(std::string_view key, Dimension d) const;
  /// An array of numbers (any length unless `expected_size` >= 0) converted to SI.
  std::vector<double> Numbers(std::string_view key, Dimension d, int expected_size = -1) const;
  std::vector<std::string> Strings(std::string_view key) const;

  TableView Table(std::string_view key) const;
  std::optional<TableView> OptionalTable(std::string_view key) const;
  /// An array of tables ([[key]] in TOML).
  std::vector<TableView> TableArray(std::string_view key) const;

  /// The dotted path of `key` in this table ("joints[2].origin_xyz").
  std::string PathOf(std::string_view key) const;
  const std::string& path() const { return path_; }
  const DataFile& file() const { return *file_; }

  /// Throws the file's error for `key`: "<file>:<line>: <path.key>: <what>".
  [[noreturn]] void Fail(std::string_view key, std::string_view what) const;

 private:
  friend class DataFile;
  TableView(const DataFile* file, const toml::table* table, std::string path)
      : file_(file), table_(table), path_(std::move(path)) {}
  const toml::node& Require(std::string_view key) const;
  int LineOf(std::string_view key) const;
  double ToNumber(const toml::node& n, std::string_view key) const;

  const DataFile* file_;
  const toml::table* table_;
  std::string path_;
};

/// A parsed TOML file. Non-copyable (views point into it); movable.
class DataFile {
 public:
  /// Parses `file`; a missing file, a file that is not a regular file or is larger than
  /// kMaxBytes, or a syntax error is an slb::Error naming the file (and line).
  static DataFile Load(const std::filesystem::path& file);
  static constexpr std::uintmax_t kMaxBytes = 4u << 20;  // 4 MiB; our largest data file is ~10 kB
  /// Parses `text` as if it were a file named `name` (tests, embedded defaults).
  static DataFile FromString(std::string_view text, std::string name);

  DataFile(DataFile&&) noexcept;
  DataFile& operator=(DataFile&&) noexcept;
  DataFile(const DataFile&) = delete;
  DataFile& operator=(const DataFile&) = delete;
  ~DataFile();

  TableView root() const;
  const std::string& name() const { return name_; }
  /// This file as TOML text with the number at each dotted key path ("neural.delay") replaced by
  /// its value (written as a float, in the file's own unit): the data files of a parameter sweep's
  /// overlay. A path that does not name a number is an slb::Error
  /// "<file>:<line>: <path>: expected a number to replace, found ..." (or "missing field").
  std::string TextWithNumbers(const std::vector<std::pair<std::string, double>>& numbers) const;
  /// SI factor of the unit this file declares for `d` in its [units] table; fails naming
  /// `units.<dimension>` when it is missing or of the wrong dimension. Dimensionless is always 1.
  double UnitFactor(Dimension d) const;

 private:
  DataFile(std::unique_ptr<toml::table> table, std::string name);
  // Refuses a [units] key that is not a dimension, or a unit that is not one of its dimension's.
  void CheckUnits() const;
  std::unique_ptr<toml::table> table_;
  std::string name_;
};

/// Where the toolkit's data files are: $SLB_DATA_DIR if set, else the source tree's data/.
std::filesystem::path DataDir();
/// Where the study protocol files are: $SLB_PROTOCOLS_DIR if set, else the source tree's protocols/.
std::filesystem::path ProtocolsDir();

}  // namespace slb
