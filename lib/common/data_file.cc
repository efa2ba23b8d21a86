#include "common/data_file.h"

#include <algorithm>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "common/error.h"
#include "common/numbers.h"

namespace slb {

namespace {
[[noreturn]] void ThrowAt(const std::string& file, int line, const std::string& field, std::string_view what) {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ':' << line;
  os << ": " << field << ": " << what;
  throw Error(os.str());
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date or time";
  }
}
}  // namespace

// ---- TableView ------------------------------------------------------------------------------

bool TableView::Has(std::string_view key) const { return table_->contains(key); }

std::vector<std::string> TableView::Keys() const {
  std::vector<std::string> keys;
  for (const auto& [k, v] : *table_) keys.emplace_back(k.str());
  return keys;
}

void TableView::RejectUnknownKeys(std::initializer_list<std::string_view> known) const {
  for (const std::string& k : Keys()) {
    if (std::find(known.begin(), known.end(), k) != known.end()) continue;
    std::string list;
    for (std::string_view s : known) {
      if (!list.empty()) list += ", ";
      list += s;
    }
    Fail(k, "unknown field (expected one of " + list + ")");
  }
}

std::string TableView::PathOf(std::string_view key) const {
  if (path_.empty()) return std::string(key);
  return path_ + "." + std::string(key);
}

int TableView::LineOf(std::string_view key) const {
  if (const toml::node* n = table_->get(key)) return static_cast<int>(n->source().begin.line);
  return static_cast<int>(table_->source().begin.line);
}

void TableView::Fail(std::string_view key, std::string_view what) const {
  ThrowAt(file_->name(), LineOf(key), PathOf(key), what);
}

const toml::node& TableView::Require(std::string_view key) const {
  const toml::node* n = table_->get(key);
  if (n == nullptr) {
    ThrowAt(file_->name(), static_cast<int>(table_->source().begin.line), PathOf(key), "missing field");
  }
  return *n;
}

double TableView::ToNumber(const toml::node& n, std::string_view key) const {
  double v = 0.0;
  if (auto f = n.as_floating_point()) {
    v = f->get();
  } else if (auto i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    ThrowAt(file_->name(), static_cast<int>(n.source().begin.line), PathOf(key),
            "expected a number, found " + TypeName(n));
  }
  if (!std::isfinite(v)) {
    ThrowAt(file_->name(), static_cast<int>(n.source().begin.line), PathOf(key), "expected a finite number");
  }
  return v;
}

double TableView::Number(std::string_view key) const { return ToNumber(Require(key), key); }

double TableView::NumberOr(std::string_view key, double fallback) const {
  return Has(key) ? Number(key) : fallback;
}

double TableView::Quantity(std::string_view key, Dimension d) const {
  const double v = Number(key);
  return v * file_->UnitFactor(d);
}

double TableView::QuantityOr(std::string_view key, Dimension d, double fallback_si) const {
  return Has(key) ? Quantity(key, d) : fallback_si;
}

double TableView::PositiveQuantity(std::string_view key, Dimension d) const {
  const double v = Quantity(key, d);
  if (!(v > 0.0)) Fail(key, "expected a value > 0");
  return v;
}

namespace {
std::string RangeText(const DataFile& f, Dimension d, double lo_si, double hi_si) {
  const double k = f.UnitFactor(d);
  std::string unit;
  if (d != Dimension::kDimensionless) unit = " (in the file's " + std::string(DimensionName(d)) + " unit)";
  return "expected a value in " + FormatNumber(lo_si / k) + " .. " + FormatNumber(hi_si / k) + unit;
}
}  // namespace

double TableView::QuantityIn(std::string_view key, Dimension d, double lo_si, double hi_si) const {
  const double v = Quantity(key, d);
  if (!(v >= lo_si && v <= hi_si)) Fail(key, RangeText(*file_, d, lo_si, hi_si) + ", got " + FormatNumber(v / file_->UnitFactor(d)));
  return v;
}

std::vector<double> TableView::NumbersIn(std::string_view key, Dimension d, double lo_si, double hi_si,
                                         int expected_size) const {
  std::vector<double> v = Numbers(key, d, expected_size);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] >= lo_si && v[i] <= hi_si)) {
      Fail(key, "element " + std::to_string(i) + ": " + RangeText(*file_, d, lo_si, hi_si) + ", got " +
                    FormatNumber(v[i] / file_->UnitFactor(d)));
    }
  }
  return v;
}

std::filesystem::path TableView::PathInside(std::string_view key) const {
  namespace fs = std::filesystem;
  const std::string text = String(key);
  const fs::path rel(text);
  if (text.empty() || rel.is_absolute()) Fail(key, "expected a path relative to this file's folder, got '" + text + "'");
  for (const fs::path& part : rel.lexically_normal()) {
    if (part == "..") Fail(key, "'" + text + "' leaves this file's folder (expected a path inside it)");
  }
  // Symbolic links inside the folder are the folder owner's choice (an overlay data directory links
  // the files it does not change) and are followed; what they reach must still be a regular file
  // (DataFile::Load).
  return fs::path(file_->name()).parent_path() / rel;
}

std::int64_t TableView::Integer(std::string_view key) const {
  const toml::node& n = Require(key);
  if (auto i = n.as_integer()) return i->get();
  Fail(key, "expected an integer, found " + TypeName(n));
}

std::int64_t TableView::IntegerOr(std::string_view key, std::int64_t fallback) const {
  return Has(key) ? Integer(key) : fallback;
}

bool TableView::Bool(std::string_view key) const {
  const toml::node& n = Require(key);
  if (auto b = n.as_boolean()) return b->get();
  Fail(key, "expected true or false, found " + TypeName(n));
}

bool TableView::BoolOr(std::string_view key, bool fallback) const { return Has(key) ? Bool(key) : fallback; }

std::string TableView::String(std::string_view key) const {
  const toml::node& n = Require(key);
  if (auto s = n.as_string()) return s->get();
  Fail(key, "expected a string, found " + TypeName(n));
}

std::string TableView::StringOr(std::string_view key, std::string_view fallback) const {
  return Has(key) ? String(key) : std::string(fallback);
}

std::vector<double> TableView::Numbers(std::string_view key, Dimension d, int expected_size) const {
  const toml::node& n = Require(key);
  const toml::array* a = n.as_array();
  if (a == nullptr) Fail(key, "expected an array of numbers, found " + TypeName(n));
  if (expected_size >= 0 && static_cast<int>(a->size()) != expected_size) {
    Fail(key, "expected " + std::to_string(expected_size) + " numbers, found " + std::to_string(a->size()));
  }
  const double factor = file_->UnitFactor(d);
  std::vector<double> out;
  out.reserve(a->size());
  for (std::size_t i = 0; i < a->size(); ++i) {
    out.push_back(ToNumber(*a->get(i), std::string(key) + "[" + std::to_string(i) + "]") * factor);
  }
  return out;
}

Eigen::Vector3d TableView::Vector3(std::string_view key, Dimension d) const {
  const std::vector<double> v = Numbers(key, d, 3);
  return {v[0], v[1], v[2]};
}

std::vector<std::string> TableView::Strings(std::string_view key) const {
  const toml::node& n = Require(key);
  const toml::array* a = n.as_array();
  if (a == nullptr) Fail(key, "expected an array of strings, found " + TypeName(n));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto* s = a->get(i)->as_string();
    if (s == nullptr) {
      ThrowAt(file_->name(), static_cast<int>(a->get(i)->source().begin.line),
              PathOf(key) + "[" + std::to_string(i) + "]", "expected a string, found " + TypeName(*a->get(i)));
    }
    out.push_back(s->get());
  }
  return out;
}

TableView TableView::Table(std::string_view key) const {
  const toml::node& n = Require(key);
  const toml::table* t = n.as_table();
  if (t == nullptr) Fail(key, "expected a table, found " + TypeName(n));
  return TableView(file_, t, PathOf(key));
}

std::optional<TableView> TableView::OptionalTable(std::string_view key) const {
  if (!Has(key)) return std::nullopt;
  return Table(key);
}

std::vector<TableView> TableView::TableArray(std::string_view key) const {
  const toml::node& n = Require(key);
  const toml::array* a = n.as_array();
  if (a == nullptr) Fail(key, "expected an array of tables ([[" + std::string(key) + "]]), found " + TypeName(n));
  std::vector<TableView> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = a->get(i)->as_table();
    const std::string p = PathOf(key) + "[" + std::to_string(i) + "]";
    if (t == nullptr) {
      ThrowAt(file_->name(), static_cast<int>(a->get(i)->source().begin.line), p, "expected a table");
    }
    out.push_back(TableView(file_, t, p));
  }
  return out;
}

// ---- DataFile -------------------------------------------------------------------------------

DataFile::DataFile(std::unique_ptr<toml::table> table, std::string name)
    : table_(std::move(table)), name_(std::move(name)) {}
DataFile::DataFile(DataFile&&) noexcept = default;
DataFile& DataFile::operator=(DataFile&&) noexcept = default;
DataFile::~DataFile() = default;

DataFile DataFile::FromString(std::string_view text, std::string name) {
  std::unique_ptr<toml::table> t;
  try {
    t = std::make_unique<toml::table>(toml::parse(text, std::string_view(name)));
  } catch (const toml::parse_error& e) {
    ThrowAt(name, static_cast<int>(e.source().begin.line), "syntax", e.description());
  }
  DataFile f(std::move(t), std::move(name));
  f.CheckUnits();
  return f;
}

void DataFile::CheckUnits() const {
  const TableView r = root();
  if (!r.Has("units")) return;
  const TableView units = r.Table("units");
  for (const std::string& key : units.Keys()) {
    const std::optional<Dimension> d = DimensionNamed(key);
    if (!d) units.Fail(key, "unknown field (expected one of " + DimensionNames() + ")");
    const std::string unit = units.String(key);
    if (!ToSiFactor(*d, unit)) {
      units.Fail(key,
                 "'" + unit + "' is not a unit of " + key + " (expected one of " + AcceptedUnits(*d) + ")");
    }
  }
}

DataFile DataFile::Load(const std::filesystem::path& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) throw Error(file.string() + ": cannot open file (no such file)");
  if (!std::filesystem::is_regular_file(status)) throw Error(file.string() + ": not a regular file (a data file is a TOML text file)");
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec || size > kMaxBytes) {
    throw Error(file.string() + ": " + (ec ? "cannot read its size" : std::to_string(size) + " bytes, over the " +
                                                                        std::to_string(kMaxBytes >> 20) + " MiB limit of a data file"));
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return FromString(ss.str(), file.string());
}

std::string DataFile::TextWithNumbers(const std::vector<std::pair<std::string, double>>& numbers) const {
  toml::table copy = *table_;  // (a copy keeps no source lines: the checks look at the original)
  for (const auto& [path, value] : numbers) {
    const auto dot = path.rfind('.');
    const std::string parent_path = dot == std::string::npos ? std::string() : path.substr(0, dot);
    const std::string key = dot == std::string::npos ? path : path.substr(dot + 1);
    const toml::table* parent = parent_path.empty() ? table_.get() : table_->at_path(parent_path).as_table();
    const toml::node* n = parent == nullptr ? nullptr : parent->get(key);
    if (n == nullptr) ThrowAt(name_, 1, path, "missing field (expected a number to replace)");
    if (!n->is_floating_point() && !n->is_integer()) {
      ThrowAt(name_, static_cast<int>(n->source().begin.line), path,
              "expected a number to replace, found " + TypeName(*n));
    }
    toml::table* target = parent_path.empty() ? &copy : copy.at_path(parent_path).as_table();
    target->insert_or_assign(key, value);
  }
  std::ostringstream os;
  os << copy << "\n";
  return os.str();
}

TableView DataFile::root() const { return TableView(this, table_.get(), ""); }

double DataFile::UnitFactor(Dimension d) const {
  if (d == Dimension::kDimensionless) return 1.0;
  const TableView r = root();
  const std::string dim(DimensionName(d));
  if (!r.Has("units")) {
    ThrowAt(name_, 1, "units." + dim, "missing field (declare the unit of every " + dim + ", one of " +
                                          AcceptedUnits(d) + ")");
  }
  const TableView units = r.Table("units");
  if (!units.Has(dim)) {
    units.Fail(dim, "missing field (expected one of " + AcceptedUnits(d) + ")");
  }
  const std::string unit = units.String(dim);
  const auto f = ToSiFactor(d, unit);
  if (!f) units.Fail(dim, "'" + unit + "' is not a unit of " + dim + " (expected one of " + AcceptedUnits(d) + ")");
  return *f;
}

std::filesystem::path DataDir() {
  if (const char* env = std::getenv("SLB_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return SLB_SOURCE_DATA_DIR;
}

std::filesystem::path ProtocolsDir() {
  if (const char* env = std::getenv("SLB_PROTOCOLS_DIR"); env != nullptr && *env != '\0') return env;
  return SLB_SOURCE_PROTOCOLS_DIR;
}

}  // namespace slb
