#include "analysis/posturography/plate_cop.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/error.h"
#include "common/sample_step.h"
#include "model/force_plate.h"
#include "store/sample_io.h"

namespace slb::analysis {
namespace {

std::string Seconds(double t_s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", t_s);
  return buf;
}

}  // namespace

CopSeries PlateCopSeries(const std::vector<store::ForcePlateSample>& rows, const std::string& what,
                         std::int64_t t0_utime, const TimeWindow& window, double min_fz_n) {
  if (rows.empty()) throw Error(what + ": no force-plate samples");
  std::map<int, int> plate_index;  // plate number -> 0-based slot
  for (const store::ForcePlateSample& r : rows) plate_index.emplace(r.plate, 0);
  if (static_cast<int>(plate_index.size()) > model::kMaxPlates)
    throw Error(what + ": " + std::to_string(plate_index.size()) + " force plates, at most " +
                std::to_string(model::kMaxPlates) + " supported");
  int slot = 0;
  for (auto& [plate, index] : plate_index) index = slot++;
  const int num_plates = slot;

  CopSeries s;
  s.plates = num_plates;
  std::vector<std::uint8_t> loaded;
  std::array<model::PlateReading, model::kMaxPlates> readings;
  if ((window.from_s && !std::isfinite(*window.from_s)) || (window.to_s && !std::isfinite(*window.to_s)) ||
      (window.from_s && window.to_s && !(*window.from_s < *window.to_s)))
    throw Error(what + ": the time window must have finite bounds, start before end");
  // The window in microseconds (exact comparisons on the integer clock).
  const auto bound = [&](const std::optional<double>& t_s) {
    return t_s ? std::optional<std::int64_t>(t0_utime + std::llround(*t_s * 1e6)) : std::nullopt;
  };
  const std::optional<std::int64_t> from_us = bound(window.from_s), to_us = bound(window.to_s);
  std::size_t i = 0;
  while (i < rows.size()) {
    const std::int64_t utime = rows[i].utime;
    if (i > 0 && utime < rows[i - 1].utime) throw Error(what + ": force-plate samples are not in time order");
    std::array<bool, model::kMaxPlates> present{};
    int count = 0;
    bool finite = true;
    for (; i < rows.size() && rows[i].utime == utime; ++i) {
      const store::ForcePlateSample& r = rows[i];
      const int k = plate_index.at(r.plate);
      if (!present[k]) ++count;
      present[k] = true;
      readings[k].origin_m = model::Vec3(r.origin_m[0], r.origin_m[1], r.origin_m[2]);
      readings[k].force_n = model::Vec3(r.force_n[0], r.force_n[1], r.force_n[2]);
      readings[k].moment_nm = model::Vec3(r.moment_nm[0], r.moment_nm[1], r.moment_nm[2]);
      finite = finite && readings[k].force_n.allFinite() && readings[k].moment_nm.allFinite() &&
               readings[k].origin_m.allFinite();
    }
    if ((from_us && utime < *from_us) || (to_us && utime >= *to_us)) continue;
    if (count < num_plates) {
      ++s.dropped_incomplete;
      continue;
    }
    const model::CopResult cop = model::CombinedCop(readings.data(), num_plates, min_fz_n);
    s.utime.push_back(utime);
    const bool ok = finite && cop.valid;
    s.x_m.push_back(ok ? cop.cop_m.x() : NAN);
    s.y_m.push_back(ok ? cop.cop_m.y() : NAN);
    loaded.push_back(ok ? 1 : 0);
  }
  if (loaded.empty() && s.dropped_incomplete > 0)
    throw Error(what + ": the " + std::to_string(num_plates) +
                " force plates never have rows at the same time (" + std::to_string(s.dropped_incomplete) +
                " sample times each missing a plate); the CoP needs plates "
                "sampled together");
  // Drop the unloaded times at both edges; one inside is an error.
  const auto first = std::find(loaded.begin(), loaded.end(), 1);
  if (first == loaded.end())
    throw Error(what + ": no force-plate sample with a loaded plate (F_z >= " + std::to_string(min_fz_n) +
                " N) in the window");
  const std::size_t b = first - loaded.begin();
  const std::size_t e = loaded.size() - (std::find(loaded.rbegin(), loaded.rend(), 1) - loaded.rbegin());
  for (std::size_t k = b; k < e; ++k) {
    if (!loaded[k])
      throw Error(
          what + ": no plate is loaded at t = " + Seconds(1e-6 * static_cast<double>(s.utime[k] - t0_utime)) +
          " (a foot lifted or a bad sample); the CoP trajectory must be continuous: choose a window "
          "without it (--from/--to)");
  }
  s.dropped_unloaded = static_cast<int>(loaded.size() - (e - b));
  s.x_m = std::vector<double>(s.x_m.begin() + b, s.x_m.begin() + e);
  s.y_m = std::vector<double>(s.y_m.begin() + b, s.y_m.begin() + e);
  s.utime = std::vector<std::int64_t>(s.utime.begin() + b, s.utime.begin() + e);
  if (s.utime.size() < 2) throw Error(what + ": fewer than 2 force-plate sample times with load");

  const std::int64_t median = MedianStepUs(s.utime);
  for (std::size_t k = 0; k + 1 < s.utime.size(); ++k) {
    const std::int64_t step = s.utime[k + 1] - s.utime[k];
    if (2 * step > 3 * median)
      throw Error(what + ": force-plate gap of " + std::to_string(step) + " us at t = " +
                  Seconds(1e-6 * static_cast<double>(s.utime[k] - t0_utime)) + " (median step " +
                  std::to_string(median) + " us); a sway trajectory needs uniform sampling");
  }
  s.fs_hz = 1e6 / static_cast<double>(median);
  return s;
}

CopSeries ReadTrialCop(store::Database* db, std::int64_t trial_id, const TimeWindow& window,
                       double min_fz_n) {
  const store::Trial trial = db->GetTrial(trial_id);
  const std::vector<store::ForcePlateSample> rows = store::ReadForcePlate(db, trial_id);
  const std::string what = db->path() + ": trial " + std::to_string(trial_id);
  if (rows.empty()) throw Error(what + ": no force-plate samples");
  const std::int64_t t0 = trial.spec.start_utime.value_or(rows.front().utime);
  return PlateCopSeries(rows, what, t0, window, min_fz_n);
}

}  // namespace slb::analysis
