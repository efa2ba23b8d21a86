// Fields of data and configuration files declared once (Drake's Serialize/Visit pattern).
//
// A struct or a loader lists each field of a table with a->Visit(key, &member, {how}) — its key,
// its unit, the values it may take, whether it may be left out — and the FieldReader `a` reads a
// TableView by that list: every field parsed and checked, a key the list does not name refused
// ("unknown field (expected one of <the list>)"), a field left out kept at the member's value
// (its default) when it is optional and refused ("missing field") when it is not, and every message
// "<file>:<line>: <field path>: <what was expected>" (common/data_file.h). Nothing else of a file
// is named: the key list of each table is the list of its visits.
//
//   template <class Archive>
//   void SolverSettings::Visit(Archive* a) {
//     a->Visit("primal_tolerance_abs", &primal_tolerance_abs, {.bound = Positive()});
//     a->Visit("max_iterations", &max_iterations, {.bound = Closed(1, 100000)});
//   }
//   a->Visit("solver", &config.solver);                    // a sub-table read by its Visit
//   a->Table("horizon", [&](auto* t) { ... });             // a table of the file's layout
//   a->Tables("mount", &mounts, [&](auto* t, Mount* m) { ... });  // [[mount]] tables
//   a->Check("stages", ok, "expected ...");                // a rule between fields
//
// Two archives walk the same visits: FieldReader reads a file, FieldChecker holds values already in
// memory (a command-line override) to the same bounds and rules, so a struct's Validate is its Visit.
//
// How it reads: the fields of a table are read in the order of their visits; at the first error
// the table's remaining fields keep their values (and rules between fields are not checked), the
// visits go on so the key list is whole, and when the table is done its unknown keys are refused
// first (a misspelt key is why a field is missing), then the first error is thrown. So a visit
// names every key its table may hold whatever the values read, and code between visits that
// needs the values read guards itself with ok().
//
// [units] is the file's (its keys are refused by DataFile when they are not dimensions): the root
// table accepts it without a visit.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/data_file.h"
#include "common/error.h"
#include "common/units.h"

namespace slb {

/// The values a number may take: lo and hi (SI), each end open or closed. The check and its
/// message ("expected a value in (0, 1], got 2") come from it.
struct Bound {
  double lo{-std::numeric_limits<double>::infinity()};
  double hi{std::numeric_limits<double>::infinity()};
  bool lo_open{false};
  bool hi_open{false};

  bool Holds(double v) const;
  /// "> 0", ">= 0", "<= 5", "in 1 .. 128", "in (0, 1]", with the ends divided by `unit_factor`.
  std::string Text(double unit_factor = 1.0) const;
};
inline constexpr double kNoBound = std::numeric_limits<double>::infinity();
constexpr Bound Positive() { return {0.0, kNoBound, true, false}; }                 // > 0
constexpr Bound NonNegative() { return {0.0, kNoBound, false, false}; }             // >= 0
constexpr Bound Closed(double lo, double hi) { return {lo, hi, false, false}; }     // [lo, hi]
constexpr Bound OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
constexpr Bound Open(double lo, double hi) { return {lo, hi, true, true}; }         // (lo, hi)
constexpr Bound ClosedOpen(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)

/// How a field is read.
struct Field {
  /// The dimension whose unit the file declares in [units]; the value is SI once read.
  Dimension unit{Dimension::kDimensionless};
  /// The values it may take (each element of an array), in SI.
  Bound bound{};
  /// May be left out: the member keeps its value.
  bool optional{false};
  /// Text only: refused when it holds a control character or malformed UTF-8 (common/text.h).
  bool printable{false};
};

/// A word of an enumerated field and the value it stands for.
template <class E>
using Word = std::pair<std::string_view, E>;

/// A struct that declares its own fields: T::Visit(FieldReader*).
class FieldReader;
template <class T>
concept VisitsFields = requires(T t, FieldReader* a) {
  t.Visit(a);
};

/// The archive that reads a table by its visits (see the file comment). Each Visit returns whether
/// the key was there and read.
class FieldReader {
 public:
  /// `root`: the file's root table, which holds [units].
  explicit FieldReader(const TableView& table, bool root = false) : table_(table), root_(root) {}

  bool Visit(std::string_view key, double* v, const Field& how = {});
  bool Visit(std::string_view key, int* v, const Field& how = {});
  bool Visit(std::string_view key, std::int64_t* v, const Field& how = {});
  bool Visit(std::string_view key, std::uint64_t* v, const Field& how = {});
  bool Visit(std::string_view key, bool* v, const Field& how = {});
  bool Visit(std::string_view key, std::string* v, const Field& how = {});
  /// A path relative to this file's folder, which it must not leave (TableView::PathInside).
  bool Visit(std::string_view key, std::filesystem::path* v, const Field& how = {});
  /// An array of strings, of any length.
  bool Visit(std::string_view key, std::vector<std::string>* v, const Field& how = {});
  /// An array of numbers, of any length.
  bool Visit(std::string_view key, std::vector<double>* v, const Field& how = {});
  /// An array of exactly v.size() numbers, into `v` (a part of a larger vector, for instance).
  bool Visit(std::string_view key, std::span<double> v, const Field& how = {});
  /// An array of exactly N numbers.
  template <std::size_t N>
  bool Visit(std::string_view key, std::array<double, N>* v, const Field& how = {}) {
    return Visit(key, std::span<double>(*v), how);
  }
  template <int N>
  bool Visit(std::string_view key, Eigen::Matrix<double, N, 1>* v, const Field& how = {}) {
    return Visit(key, std::span<double>(v->data(), N), how);
  }
  /// One of `words`: "unknown <key> 'x' (expected a, b or c)" otherwise.
  template <class E, std::size_t N>
  bool Visit(std::string_view key, E* v, const std::array<Word<E>, N>& words, const Field& how = {}) {
    std::string word;
    if (!Visit(key, &word, how)) return false;
    for (const auto& [w, value] : words) {
      if (w == word) {
        *v = value;
        return true;
      }
    }
    std::vector<std::string_view> list;
    for (const auto& [w, value] : words) list.push_back(w);
    return Refuse(key, "unknown " + std::string(key) + " '" + word + "' (expected " + WordList(list) + ")");
  }
  /// A sub-table read by T::Visit.
  template <VisitsFields T>
  bool Visit(std::string_view key, T* v, const Field& how = {}) {
    return Table(
        key, [v](FieldReader* t) { v->Visit(t); }, how);
  }
  /// An array of tables ([[key]]), each read by T::Visit, appended to `v`.
  template <VisitsFields T>
  bool Visit(std::string_view key, std::vector<T>* v, const Field& how = {}) {
    return Tables(
        key, v, [](FieldReader* t, T* e) { e->Visit(t); }, how);
  }

  /// A sub-table of the file's layout, read by visit(FieldReader*).
  template <class Fn>
  bool Table(std::string_view key, Fn&& visit, const Field& how = {}) {
    if (!Start(key, how)) return false;
    Guard([&] {
      FieldReader child(table_.Table(key));
      visit(&child);
      child.Finish();
    });
    return ok();
  }
  /// An array of tables ([[key]]): each element T{} read by visit(FieldReader*, T*) and appended.
  template <class T, class Fn>
  bool Tables(std::string_view key, std::vector<T>* out, Fn&& visit, const Field& how = {}) {
    if (!Start(key, how)) return false;
    Guard([&] {
      for (const TableView& element : table_.TableArray(key)) {
        FieldReader child(element);
        T value{};
        visit(&child, &value);
        child.Finish();
        out->push_back(std::move(value));
      }
    });
    return ok();
  }
  /// Whether `key` holds an array of tables ([[key]]), for a field that may be written two ways.
  bool HoldsTables(std::string_view key) const;

  /// Declares a key that another reader of the same file reads (the loader says which): known
  /// here, not read.
  void ReadElsewhere(std::string_view key) { Start(key, {.optional = true}); }

  /// The keys of this table in the file's order, for a table whose keys are data (segment names,
  /// marker names): each one visited is known.
  std::vector<std::string> Keys() const { return table_.Keys(); }

  /// A rule between fields: when `ok` is false (and no field of this table failed before), the
  /// table fails at `key` with `what`.
  void Check(std::string_view key, bool ok, std::string_view what);
  /// No field of this table has failed so far.
  bool ok() const { return !error_.has_value(); }
  /// Refuses a key no visit named, then throws the first error of the table's fields.
  void Finish();
  /// The table being read (for messages; its fields are read through the visits).
  const TableView& table() const { return table_; }

 private:
  // Declares `key`; true when it is there to read (false when absent, refused when required and
  // absent, or after an error).
  bool Start(std::string_view key, const Field& how);
  // Records the table's first error "<file>:<line>: <path.key>: <what>"; returns false.
  bool Refuse(std::string_view key, std::string_view what);
  bool CheckBound(std::string_view key, double si, const Field& how, const std::string& element = "");
  static std::string WordList(const std::vector<std::string_view>& words);
  template <class Fn>
  void Guard(Fn&& fn) {
    try {
      fn();
    } catch (const Error& e) {
      if (!error_) error_ = e;
    }
  }

  TableView table_;
  bool root_{false};
  std::vector<std::string> names_;
  std::optional<Error> error_;
};

/// The archive that checks values already in memory by the same visits: a configuration built or
/// changed in code (a command-line override) is held to the bounds and rules its file is. The first
/// value that is not finite, outside its field's bound, or a rule that fails is an slb::Error
/// "<source>: <field path>: <what was expected>". Nothing is read or written.
class FieldChecker {
 public:
  explicit FieldChecker(std::string source, std::string path = "")
      : source_(std::move(source)), path_(std::move(path)) {}

  bool Visit(std::string_view key, double* v, const Field& how = {}) { return CheckNumber(key, *v, how); }
  template <class I>
  requires std::is_integral_v<I>
  bool Visit(std::string_view key, I* v, const Field& how = {}) {
    if (std::is_same_v<I, bool> || how.bound.Holds(static_cast<double>(*v))) return true;
    Fail(key, "expected an integer " + how.bound.Text() + ", got " + std::to_string(*v));
  }
  bool Visit(std::string_view key, std::span<double> v, const Field& how = {}) {
    for (std::size_t i = 0; i < v.size(); ++i)
      CheckNumber(key, v[i], how, "element " + std::to_string(i) + ": ");
    return true;
  }
  template <std::size_t N>
  bool Visit(std::string_view key, std::array<double, N>* v, const Field& how = {}) {
    return Visit(key, std::span<double>(*v), how);
  }
  template <int N>
  bool Visit(std::string_view key, Eigen::Matrix<double, N, 1>* v, const Field& how = {}) {
    return Visit(key, std::span<double>(v->data(), N), how);
  }
  bool Visit(std::string_view key, std::vector<double>* v, const Field& how = {}) {
    return Visit(key, std::span<double>(*v), how);
  }
  template <VisitsFields T>
  bool Visit(std::string_view key, T* v, const Field& how = {}) {
    return Table(
        key, [v](auto* t) { v->Visit(t); }, how);
  }
  template <class Fn>
  bool Table(std::string_view key, Fn&& visit, const Field& = {}) {
    FieldChecker child(source_, PathOf(key));
    visit(&child);
    return true;
  }
  void Check(std::string_view key, bool ok, std::string_view what) {
    if (!ok) Fail(key, what);
  }
  bool ok() const { return true; }  // the first failure throws

 private:
  bool CheckNumber(std::string_view key, double v, const Field& how, const std::string& element = "");
  std::string PathOf(std::string_view key) const;
  [[noreturn]] void Fail(std::string_view key, std::string_view what) const;

  std::string source_;
  std::string path_;
};

/// Reads `file`'s root table with visit(FieldReader*) and finishes it: throws the first error.
template <class Fn>
void ReadFields(const DataFile& file, Fn&& visit) {
  FieldReader root(file.root(), /*root=*/true);
  visit(&root);
  root.Finish();
}

}  // namespace slb
