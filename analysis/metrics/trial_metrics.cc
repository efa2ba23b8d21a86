#include "analysis/metrics/trial_metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <unordered_map>

#include "analysis/metrics/runs.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/sample_step.h"
#include "model/body_pose.h"
#include "model/force_plate.h"

namespace slb::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One plate's stream, filtered in place.
struct PlateStream {
  std::vector<std::int64_t> utime;
  std::array<std::vector<double>, 6> fm;  // Fx Fy Fz Mx My Mz
  std::array<double, 3> origin{};
  std::vector<std::uint8_t> valid;
  std::size_t cursor{0};
};

std::string Percent(int count, int total) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%d of %d frames valid (%.0f%%)", count, total,
                total > 0 ? 100.0 * count / total : 0.0);
  return buf;
}

std::string Fixed2(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

StudyModels LoadStudyModels(const MetricsParams& params) {
  const auto dir = DataDir();
  StudyModels m;
  m.marker_set = model::LoadMarkerSet(dir / params.marker_set);
  m.backpack = model::LoadBackpack(dir / params.backpack);
  m.anthropometrics = model::LoadAnthropometricTable(dir / params.anthropometrics);
  return m;
}

TrialSeries ComputeTrialMetrics(const StudyModels& models, const MetricsParams& params, double height_m,
                                double mass_kg, bool with_backpack, const TrialInputs& inputs) {
  TrialSeries s;
  const model::MarkerSet& set = models.marker_set;
  const int n = static_cast<int>(inputs.mocap.size());
  const int nm = set.size();
  s.frames = n;
  s.frames_expected = n;
  s.t_s.resize(n);
  for (auto* v : {&s.sup_x, &s.sup_y, &s.com_x, &s.com_y, &s.cop_x, &s.cop_y, &s.com_sup_m, &s.cop_sup_m,
                  &s.grf_x_n, &s.grf_y_n}) {
    v->assign(n, kNaN);
  }
  std::vector<std::int64_t> ut(n);
  for (int f = 0; f < n; ++f) {
    ut[f] = inputs.mocap[f].utime;
    if (f > 0 && ut[f] < ut[f - 1]) throw Error("motion-capture frames are not in time order");
    s.t_s[f] = 1e-6 * static_cast<double>(ut[f] - inputs.start_utime);
  }
  const std::int64_t step_us = MedianStepUs(ut);
  if (n < 2 || step_us <= 0) {
    s.com_excluded = s.cop_excluded = true;
    s.com_reason = s.cop_reason = "fewer than two motion-capture frames";
    s.com_sup_mean_m = s.cop_sup_mean_m = s.com_sup_max_m = s.cop_sup_max_m = kNaN;
    return s;
  }
  s.fs_hz = 1e6 / static_cast<double>(step_us);
  const TransferFunction tf = ButterworthLowPass(params.order, params.cutoff_hz, s.fs_hz);
  const auto max_gap_us = static_cast<std::int64_t>(std::llround(params.max_frame_gap_factor * step_us));

  // 1. Markers: wide arrays in the marker set's order, filtered per run.
  std::unordered_map<std::string, int> index;
  for (int i = 0; i < nm; ++i) index[set.markers[i].name] = i;
  std::vector<std::array<std::vector<double>, 3>> pos(nm);
  std::vector<std::vector<std::uint8_t>> seen(nm, std::vector<std::uint8_t>(n, 0));
  for (auto& p : pos) {
    for (auto& c : p) c.assign(n, 0.0);
  }
  for (int f = 0; f < n; ++f) {
    for (const store::MarkerPosition& m : inputs.mocap[f].markers) {
      const auto it = index.find(m.name);
      if (it == index.end() || m.occluded) continue;
      const auto& x = m.position_m;
      if (!(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]))) continue;
      for (int c = 0; c < 3; ++c) pos[it->second][c][f] = x[c];
      seen[it->second][f] = 1;
    }
  }
  // The marker set's markers this trial never has (a file labelled with other names, a marker
  // that fell off): said with an exclusion, so the reader knows what to rename or re-label.
  std::string never_seen;
  for (int i = 0; i < nm; ++i) {
    if (std::find(seen[i].begin(), seen[i].end(), 1) != seen[i].end()) continue;
    never_seen += (never_seen.empty() ? "" : ", ") + set.markers[i].name;
  }
  if (!never_seen.empty())
    never_seen = "markers of the marker set never seen in this trial: " + never_seen + "; ";
  for (int i = 0; i < nm; ++i) {
    const auto runs = ValidRuns(seen[i], ut, max_gap_us);
    for (int c = 0; c < 3; ++c) FilterRuns(tf, params.pad, runs, &pos[i][c], &seen[i]);
  }

  // 2. Plates: grouped by plate, filtered per run, interpolated onto the frame times below.
  std::map<int, PlateStream> plates;
  for (const store::ForcePlateSample& p : inputs.plates) {
    PlateStream& ps = plates[p.plate];
    if (!ps.utime.empty() && p.utime < ps.utime.back()) throw Error("force-plate samples are not in time order");
    ps.utime.push_back(p.utime);
    bool finite = true;
    for (int c = 0; c < 3; ++c) {
      ps.fm[c].push_back(p.force_n[c]);
      ps.fm[3 + c].push_back(p.moment_nm[c]);
      finite = finite && std::isfinite(p.force_n[c]) && std::isfinite(p.moment_nm[c]);
    }
    ps.origin = p.origin_m;
    ps.valid.push_back(finite ? 1 : 0);
  }
  if (static_cast<int>(plates.size()) > model::kMaxPlates) {
    throw Error("force plates: " + std::to_string(plates.size()) + " plates, at most " +
                std::to_string(model::kMaxPlates) + " supported");
  }
  std::int64_t plate_gap_us = 0;
  for (auto& [id, ps] : plates) {
    const std::int64_t plate_step = MedianStepUs(ps.utime);
    if (plate_step <= 0) {
      std::fill(ps.valid.begin(), ps.valid.end(), 0);
      continue;
    }
    const double plate_fs = 1e6 / static_cast<double>(plate_step);
    const TransferFunction plate_tf = ButterworthLowPass(params.order, params.cutoff_hz, plate_fs);
    plate_gap_us = static_cast<std::int64_t>(std::llround(params.max_frame_gap_factor * plate_step));
    const auto runs = ValidRuns(ps.valid, ps.utime, plate_gap_us);
    for (auto& component : ps.fm) FilterRuns(plate_tf, params.pad, runs, &component, &ps.valid);
  }

  // 3. Arms: joint streams per arm (resampled per frame below).
  const int num_arms = with_backpack ? static_cast<int>(models.backpack.arms.size()) : 0;
  std::vector<std::vector<std::int64_t>> arm_t(num_arms);
  std::vector<std::vector<model::FullJoints>> arm_q(num_arms);
  for (const ArmJointSample& a : inputs.arms) {
    if (a.arm < 0 || a.arm >= num_arms) continue;
    if (!arm_t[a.arm].empty() && a.utime < arm_t[a.arm].back()) throw Error("arm_status samples are not in time order");
    arm_t[a.arm].push_back(a.utime);
    arm_q[a.arm].push_back(Eigen::Map<const model::FullJoints>(a.q_rad.data()));
  }
  std::string arm_problem;
  for (int a = 0; a < num_arms; ++a) {
    if (arm_t[a].empty()) arm_problem = "no arm_status samples for arm " + std::to_string(a);
  }
  const auto arm_gap_us = static_cast<std::int64_t>(std::llround(params.max_arm_gap_s * 1e6));
  std::vector<std::size_t> arm_cursor(num_arms, 0);

  model::SystemModel system;
  system.human = model::ComputeHumanSegments(models.anthropometrics, height_m, mass_kg);
  if (with_backpack) system.backpack = models.backpack;
  system.mode = model::HumanComMode::kTrunkAndLegs;

  // 4. Per frame.
  model::MarkerFrame frame(nm);
  model::BodyPose body;
  model::SystemData data;
  std::array<model::FullJoints, model::kMaxArms> q;
  for (auto& qa : q) qa.setZero();
  std::array<model::PlateReading, model::kMaxPlates> readings;
  double com_sum = 0.0, cop_sum = 0.0;
  for (int f = 0; f < n; ++f) {
    for (int i = 0; i < nm; ++i) {
      frame.occluded[i] = seen[i][f] ? 0 : 1;
      for (int c = 0; c < 3; ++c) frame.position(c, i) = seen[i][f] ? pos[i][c][f] : kNaN;
    }
    model::EstimateBodyPose(set, models.backpack.in_trunk, frame, &body);
    if (!body.hips_valid) continue;
    s.sup_x[f] = body.sup.x();
    s.sup_y[f] = body.sup.y();

    bool arms_ok = arm_problem.empty();
    for (int a = 0; a < num_arms && arms_ok; ++a) {
      std::size_t i0 = 0;
      double w = 0.0;
      if (!Bracket(arm_t[a], ut[f], arm_gap_us, &arm_cursor[a], &i0, &w)) {
        arms_ok = false;
        break;
      }
      q[a] = w == 0.0 ? arm_q[a][i0] : ((1.0 - w) * arm_q[a][i0] + w * arm_q[a][i0 + 1]).eval();
      if (!q[a].allFinite()) arms_ok = false;
    }
    if (body.trunk_valid && arms_ok) {
      model::ComputeSystem(system, body, q, &data);
      s.com_x[f] = data.com.x();
      s.com_y[f] = data.com.y();
      s.com_sup_m[f] = std::hypot(data.com.x() - body.sup.x(), data.com.y() - body.sup.y());
      com_sum += s.com_sup_m[f];
      s.com_sup_max_m = std::max(s.com_sup_max_m, s.com_sup_m[f]);
      ++s.com_valid;
    }

    bool plates_ok = !plates.empty();
    int np = 0;
    for (auto& [id, ps] : plates) {
      std::size_t i0 = 0;
      double w = 0.0;
      if (!Bracket(ps.utime, ut[f], plate_gap_us, &ps.cursor, &i0, &w) || !ps.valid[i0] ||
          (w != 0.0 && !ps.valid[i0 + 1])) {
        plates_ok = false;
        break;
      }
      model::PlateReading& r = readings[np++];
      r.origin_m = model::Vec3(ps.origin[0], ps.origin[1], ps.origin[2]);
      for (int c = 0; c < 3; ++c) {
        const double fv = w == 0.0 ? ps.fm[c][i0] : (1.0 - w) * ps.fm[c][i0] + w * ps.fm[c][i0 + 1];
        const double mv = w == 0.0 ? ps.fm[3 + c][i0] : (1.0 - w) * ps.fm[3 + c][i0] + w * ps.fm[3 + c][i0 + 1];
        r.force_n(c) = fv;
        r.moment_nm(c) = mv;
      }
    }
    if (!plates_ok) continue;
    const model::CopResult cop = model::CombinedCop(readings.data(), np, params.min_fz_n);
    model::Vec2 f_xy = model::Vec2::Zero();
    for (int p = 0; p < np; ++p) f_xy += readings[p].force_n.head<2>();
    s.grf_x_n[f] = -f_xy.x();  // the plates store the force on them; the GRF on the body is its negative
    s.grf_y_n[f] = -f_xy.y();
    ++s.grf_valid;
    if (!cop.valid) continue;
    s.cop_x[f] = cop.cop_m.x();
    s.cop_y[f] = cop.cop_m.y();
    s.cop_sup_m[f] = (cop.cop_m - body.sup).norm();
    cop_sum += s.cop_sup_m[f];
    s.cop_sup_max_m = std::max(s.cop_sup_max_m, s.cop_sup_m[f]);
    ++s.cop_valid;
  }

  // Against the frames the trial should have, not only those present.
  s.frames_expected = n;
  if (inputs.duration_s && std::isfinite(*inputs.duration_s) && *inputs.duration_s > 0) {
    const double implied = std::round(*inputs.duration_s * s.fs_hz);
    if (implied > n) s.frames_expected = implied < 1e9 ? static_cast<int>(implied) : 1'000'000'000;
  }
  const int expected = s.frames_expected;
  const std::string missing =
      expected > n ? "; " + std::to_string(expected - n) + " of the " + std::to_string(expected) + " frames its " +
                         Fixed2(*inputs.duration_s) + " s imply are missing"
                   : std::string();
  const double needed = params.min_valid_fraction * expected;
  s.com_sup_mean_m = s.com_valid > 0 ? com_sum / s.com_valid : kNaN;
  s.cop_sup_mean_m = s.cop_valid > 0 ? cop_sum / s.cop_valid : kNaN;
  if (s.com_valid == 0 || s.com_valid < needed) {
    s.com_excluded = true;
    s.com_reason = (arm_problem.empty() ? std::string() : arm_problem + "; ") + never_seen + "CoM-SUP: " +
                   Percent(s.com_valid, expected) + missing;
    s.com_sup_mean_m = s.com_sup_max_m = kNaN;
  }
  if (s.cop_valid == 0 || s.cop_valid < needed) {
    s.cop_excluded = true;
    s.cop_reason = (plates.empty() ? std::string("no force-plate samples; ") : std::string()) + never_seen +
                   "CoP-SUP: " + Percent(s.cop_valid, expected) + missing;
    s.cop_sup_mean_m = s.cop_sup_max_m = kNaN;
  }
  return s;
}

}  // namespace slb::analysis
