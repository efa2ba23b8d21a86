#include "common/config_fields.h"

#include <algorithm>
#include <cmath>

#include "common/numbers.h"
#include "common/text.h"

namespace slb {

bool Bound::Holds(double v) const {
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string Bound::Text(double unit_factor) const {
  const std::string l = FormatNumber(lo / unit_factor), h = FormatNumber(hi / unit_factor);
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && !has_hi) return (lo_open ? "> " : ">= ") + l;
  if (!has_lo && has_hi) return (hi_open ? "< " : "<= ") + h;
  if (!has_lo && !has_hi) return "of any finite size";
  if (!lo_open && !hi_open) return "in " + l + " .. " + h;
  return std::string("in ") + (lo_open ? "(" : "[") + l + ", " + h + (hi_open ? ")" : "]");
}

bool FieldChecker::CheckNumber(std::string_view key, double v, const Field& how, const std::string& element) {
  if (!std::isfinite(v)) Fail(key, element + "expected a finite value, got " + FormatNumber(v));
  if (!how.bound.Holds(v))
    Fail(key, element + "expected a value " + how.bound.Text() + ", got " + FormatNumber(v));
  return true;
}

std::string FieldChecker::PathOf(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void FieldChecker::Fail(std::string_view key, std::string_view what) const {
  throw Error(source_ + ": " + PathOf(key) + ": " + std::string(what));
}

bool FieldReader::Start(std::string_view key, const Field& how) {
  if (std::find(names_.begin(), names_.end(), key) == names_.end()) names_.emplace_back(key);
  if (error_) return false;
  if (table_.Has(key)) return true;
  if (!how.optional) Refuse(key, "missing field");  // at the table's line
  return false;
}

bool FieldReader::Refuse(std::string_view key, std::string_view what) {
  Guard([&] { table_.Fail(key, what); });
  return false;
}

void FieldReader::Check(std::string_view key, bool ok, std::string_view what) {
  if (!ok && !error_) Refuse(key, what);
}

bool FieldReader::CheckBound(std::string_view key, double si, const Field& how, const std::string& element) {
  if (how.bound.Holds(si)) return true;
  const double k = table_.file().UnitFactor(how.unit);
  const bool finite_end = std::isfinite(how.bound.lo) || std::isfinite(how.bound.hi);
  const bool scaled = how.unit != Dimension::kDimensionless && finite_end && k != 1.0;
  return Refuse(key,
                element + "expected a value " + how.bound.Text(k) +
                    (scaled ? " (in the file's " + std::string(DimensionName(how.unit)) + " unit)" : "") +
                    ", got " + FormatNumber(si / k));
}

bool FieldReader::Visit(std::string_view key, double* v, const Field& how) {
  if (!Start(key, how)) return false;
  double x = 0.0;
  Guard([&] { x = table_.Quantity(key, how.unit); });
  if (!ok() || !CheckBound(key, x, how)) return false;
  *v = x;
  return true;
}

namespace {
std::string IntegerText(const Bound& b) { return "expected an integer " + b.Text(); }
}  // namespace

bool FieldReader::Visit(std::string_view key, std::int64_t* v, const Field& how) {
  if (!Start(key, how)) return false;
  std::int64_t x = 0;
  Guard([&] { x = table_.Integer(key); });
  if (!ok()) return false;
  if (!how.bound.Holds(static_cast<double>(x))) {
    return Refuse(key, IntegerText(how.bound) + ", got " + std::to_string(x));
  }
  *v = x;
  return true;
}

bool FieldReader::Visit(std::string_view key, int* v, const Field& how) {
  std::int64_t x = *v;
  if (!Visit(key, &x, how)) return false;
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()) {
    return Refuse(key, "expected an integer in " + std::to_string(std::numeric_limits<int>::min()) + " .. " +
                           std::to_string(std::numeric_limits<int>::max()) + ", got " + std::to_string(x));
  }
  *v = static_cast<int>(x);
  return true;
}

bool FieldReader::Visit(std::string_view key, std::uint64_t* v, const Field& how) {
  Field within = how;
  within.bound.lo = std::max(how.bound.lo, 0.0);
  std::int64_t x = 0;
  if (!Visit(key, &x, within)) return false;
  *v = static_cast<std::uint64_t>(x);
  return true;
}

bool FieldReader::Visit(std::string_view key, bool* v, const Field& how) {
  if (!Start(key, how)) return false;
  bool x = false;
  Guard([&] { x = table_.Bool(key); });
  if (!ok()) return false;
  *v = x;
  return true;
}

bool FieldReader::Visit(std::string_view key, std::string* v, const Field& how) {
  if (!Start(key, how)) return false;
  std::string x;
  Guard([&] { x = table_.String(key); });
  if (!ok()) return false;
  if (how.printable) {
    if (const auto reason = UnprintableReason(x)) {
      return Refuse(key, "'" + Escaped(x) + "' " + *reason + " (expected printable text)");
    }
  }
  *v = std::move(x);
  return true;
}

bool FieldReader::Visit(std::string_view key, std::filesystem::path* v, const Field& how) {
  if (!Start(key, how)) return false;
  std::filesystem::path x;
  Guard([&] { x = table_.PathInside(key); });
  if (!ok()) return false;
  *v = std::move(x);
  return true;
}

bool FieldReader::Visit(std::string_view key, std::vector<std::string>* v, const Field& how) {
  if (!Start(key, how)) return false;
  std::vector<std::string> x;
  Guard([&] { x = table_.Strings(key); });
  if (!ok()) return false;
  if (how.printable) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (const auto reason = UnprintableReason(x[i])) {
        return Refuse(key, "element " + std::to_string(i) + ": '" + Escaped(x[i]) + "' " + *reason +
                               " (expected printable text)");
      }
    }
  }
  *v = std::move(x);
  return true;
}

bool FieldReader::Visit(std::string_view key, std::vector<double>* v, const Field& how) {
  if (!Start(key, how)) return false;
  std::vector<double> x;
  Guard([&] { x = table_.Numbers(key, how.unit); });
  if (!ok()) return false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!CheckBound(key, x[i], how, "element " + std::to_string(i) + ": ")) return false;
  }
  *v = std::move(x);
  return true;
}

bool FieldReader::Visit(std::string_view key, std::span<double> v, const Field& how) {
  if (!Start(key, how)) return false;
  std::vector<double> x;
  Guard([&] { x = table_.Numbers(key, how.unit, static_cast<int>(v.size())); });
  if (!ok()) return false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!CheckBound(key, x[i], how, "element " + std::to_string(i) + ": ")) return false;
  }
  std::copy(x.begin(), x.end(), v.begin());
  return true;
}

std::string FieldReader::WordList(const std::vector<std::string_view>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out += i + 1 == words.size() ? " or " : ", ";
    out += words[i];
  }
  return out;
}

bool FieldReader::HoldsTables(std::string_view key) const {
  if (!table_.Has(key)) return false;
  try {
    table_.TableArray(key);
    return true;
  } catch (const Error&) {
    return false;
  }
}

void FieldReader::Finish() {
  for (const std::string& k : table_.Keys()) {
    if (root_ && k == "units") continue;
    if (std::find(names_.begin(), names_.end(), k) != names_.end()) continue;
    std::string list;
    for (const std::string& n : names_) list += (list.empty() ? "" : ", ") + n;
    if (root_) list += (list.empty() ? "" : ", ") + std::string("units");
    table_.Fail(k, "unknown field (expected one of " + list + ")");
  }
  if (error_) throw *error_;
}

}  // namespace slb
