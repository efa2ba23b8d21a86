#include "analysis/export/c3d_export.h"

#include "common/file_write.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/file_write.h"
#include "common/sample_step.h"
#include "model/study.h"
#include "store/sample_io.h"

namespace slb::analysis {
namespace {

// The sampling period of the times `t` (µs): the median step (common/sample_step.h) locates the
// grid; the period is the whole span over the number of grid steps in it (each step between
// distinct times counted as round(step / median)), so a rate like 600 Hz, whose period is not a
// whole number of microseconds, comes out exact rather than 1e6 / 1667 us. 0 for fewer than two
// distinct times.
double Period(std::vector<std::int64_t> t) {
  const double median = static_cast<double>(MedianStepUs(t));
  if (median <= 0.0) return 0.0;
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  double grid_steps = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    grid_steps += std::max(1.0, std::round(static_cast<double>(t[k] - t[k - 1]) / median));
  }
  return static_cast<double>(t.back() - t.front()) / grid_steps;
}

// The corners the import recorded, by plate number (empty when there is no c3d_import event).
std::map<int, std::array<Eigen::Vector3d, 4>> RecordedCorners(store::Database* db,
                                                              const store::Trial& trial) {
  std::map<int, std::array<Eigen::Vector3d, 4>> out;
  for (const store::Event& e : db->ListEvents(trial.spec.session_id)) {
    if (e.trial_id != trial.id || e.kind != model::EventKindName(model::EventKind::kC3dImport)) continue;
    const nlohmann::json j = nlohmann::json::parse(e.detail, nullptr, false);
    if (j.is_discarded() || !j.contains("plates") || !j["plates"].is_array()) continue;
    for (const auto& p : j["plates"]) {
      try {
        std::array<Eigen::Vector3d, 4> c;
        for (int k = 0; k < 4; ++k)
          for (int a = 0; a < 3; ++a) c[k][a] = p.at("corners_m").at(k).at(a).get<double>();
        out[p.at("plate").get<int>()] = c;
      } catch (const nlohmann::json::exception&) {
        // a detail written by another tool: the nominal outline is used
      }
    }
  }
  return out;
}

}  // namespace

c3d::C3dWriteData TrialC3dData(store::Database* db, std::int64_t trial_id, C3dExportSummary* summary) {
  const store::Trial trial = db->GetTrial(trial_id);
  const std::string what = db->path() + ": trial " + std::to_string(trial_id);
  const std::vector<store::MocapFrame> mocap = store::ReadMocapFrames(db, trial_id);
  const std::vector<store::ForcePlateSample> rows = store::ReadForcePlate(db, trial_id);
  if (mocap.empty() && rows.empty()) throw Error(what + ": no markers and no force plates to export");
  *summary = {};
  c3d::C3dWriteData d;

  // Plates: their numbers, rate and origin.
  std::map<int, int> plate_slot;
  std::vector<std::int64_t> plate_times;
  for (const auto& r : rows) {
    plate_slot.emplace(r.plate, 0);
    plate_times.push_back(r.utime);
  }
  int slot = 0;
  for (auto& [plate, s] : plate_slot) s = slot++;
  const double plate_step = Period(plate_times);
  if (!rows.empty() && plate_step <= 0) throw Error(what + ": fewer than two force-plate sample times");

  // Frames: rate and grid.
  double frame_step = 0.0;
  std::int64_t u0 = 0;
  if (!mocap.empty()) {
    std::vector<std::int64_t> t;
    for (const auto& f : mocap) t.push_back(f.utime);
    frame_step = Period(t);
    if (frame_step <= 0) throw Error(what + ": fewer than two motion-capture frames");
    u0 = mocap.front().utime;
  } else {
    frame_step = plate_step;
    u0 = *std::min_element(plate_times.begin(), plate_times.end());
  }
  d.point_rate_hz = 1e6 / frame_step;
  d.analog_per_frame = 1;
  if (!rows.empty()) {
    const double ratio = frame_step / plate_step;
    d.analog_per_frame = static_cast<int>(std::lround(ratio));
    if (d.analog_per_frame < 1 || std::abs(ratio - d.analog_per_frame) > 0.01)
      throw Error(what + ": the force plates' rate (" + std::to_string(1e6 / plate_step) +
                  " Hz) is not a whole multiple of the motion-capture rate (" +
                  std::to_string(d.point_rate_hz) + " Hz); a C3D file cannot hold both");
  }
  const double frame_us = frame_step;
  std::map<std::string, int> point_index;
  std::vector<std::pair<int, const store::MocapFrame*>> placed;
  int last_frame = 0;
  for (const auto& f : mocap) {
    const double k = (f.utime - u0) / frame_us;
    const long kr = std::lround(k);
    if (std::abs(k - kr) > 0.25)
      throw Error(what + ": frame at utime " + std::to_string(f.utime) + " us is " + std::to_string(k - kr) +
                  " periods off the " + std::to_string(d.point_rate_hz) + " Hz grid");
    if (!placed.empty() && kr <= placed.back().first)
      throw Error(what + ": two frames fall on frame " + std::to_string(kr) + " of the " +
                  std::to_string(d.point_rate_hz) + " Hz grid");
    placed.emplace_back(static_cast<int>(kr), &f);
    last_frame = static_cast<int>(kr);
    for (const auto& m : f.markers) {
      if (point_index.emplace(m.name, static_cast<int>(d.point_labels.size())).second)
        d.point_labels.push_back(m.name);
    }
  }
  d.num_frames = mocap.empty() ? 0 : last_frame + 1;
  if (mocap.empty()) {
    const std::int64_t u_end = *std::max_element(plate_times.begin(), plate_times.end());
    d.num_frames = static_cast<int>(std::lround(static_cast<double>(u_end - u0) / frame_us)) + 1;
  }
  const int np = static_cast<int>(d.point_labels.size());
  d.xyz_m.assign(static_cast<std::size_t>(d.num_frames) * np * 3, std::nan(""));
  for (const auto& [k, f] : placed) {
    for (const auto& m : f->markers) {
      if (m.occluded) continue;
      double* x = &d.xyz_m[(static_cast<std::size_t>(k) * np + point_index.at(m.name)) * 3];
      for (int a = 0; a < 3; ++a) x[a] = m.position_m[a];
    }
  }

  // Plate geometry: the recorded corners when their centre is the stored origin, else nominal.
  const int nplates = static_cast<int>(plate_slot.size());
  const auto recorded = RecordedCorners(db, trial);
  std::vector<Eigen::Vector3d> origin(nplates), centre(nplates);
  std::vector<Eigen::Matrix3d> rotation(nplates);
  for (const auto& r : rows)
    origin[plate_slot.at(r.plate)] = Eigen::Vector3d(r.origin_m[0], r.origin_m[1], r.origin_m[2]);
  summary->recorded_corners = nplates > 0;
  for (const auto& [plate, s] : plate_slot) {
    c3d::C3dWriteData::Plate out;
    const auto it = recorded.find(plate);
    bool use = it != recorded.end();
    if (use) {
      const auto& c = it->second;
      use = ((c[0] + c[1] + c[2] + c[3]) / 4.0 - origin[s]).norm() < 1e-6;
    }
    if (use) {
      out.corners_m = it->second;
    } else {
      summary->recorded_corners = false;
      const double h = 0.25;  // half side of the nominal square, m
      const Eigen::Vector3d o = origin[s];
      out.corners_m = {o + Eigen::Vector3d(h, -h, 0), o + Eigen::Vector3d(-h, -h, 0),
                       o + Eigen::Vector3d(-h, h, 0), o + Eigen::Vector3d(h, h, 0)};
    }
    // The plate frame exactly as a reader derives it from CORNERS (analysis/io/c3d/force_plates.h).
    const Eigen::Vector3d x = (out.corners_m[0] - out.corners_m[1]).normalized();
    const Eigen::Vector3d z = x.cross(out.corners_m[0] - out.corners_m[3]).normalized();
    rotation[s].col(0) = x;
    rotation[s].col(2) = z;
    rotation[s].col(1) = z.cross(x);
    centre[s] = (out.corners_m[0] + out.corners_m[1] + out.corners_m[2] + out.corners_m[3]) / 4.0;
    out.origin_m = Eigen::Vector3d::Zero();
    for (int c = 0; c < 6; ++c) out.channels[c] = 6 * s + c;
    d.plates.push_back(out);
    static const char* kAxes[] = {"x", "y", "z"};
    for (int c = 0; c < 3; ++c) {
      d.analog_labels.push_back("F" + std::string(kAxes[c]) + std::to_string(plate + 1));
      d.analog_units.push_back("N");
    }
    for (int c = 0; c < 3; ++c) {
      d.analog_labels.push_back("M" + std::string(kAxes[c]) + std::to_string(plate + 1));
      d.analog_units.push_back("Nmm");
    }
  }
  const int na = static_cast<int>(d.analog_labels.size());
  const long total = static_cast<long>(d.num_frames) * d.analog_per_frame;
  d.analog.assign(static_cast<std::size_t>(total) * na, 0.0);
  std::vector<std::uint8_t> filled(static_cast<std::size_t>(total) * (nplates > 0 ? nplates : 1), 0);
  const double sample_us = frame_us / d.analog_per_frame;
  for (const auto& r : rows) {
    const long s = std::lround((r.utime - u0) / sample_us);
    if (s < 0 || s >= total) {
      ++summary->samples_outside;
      continue;
    }
    const int p = plate_slot.at(r.plate);
    const Eigen::Vector3d f(r.force_n[0], r.force_n[1], r.force_n[2]);
    const Eigen::Vector3d m_o(r.moment_nm[0], r.moment_nm[1], r.moment_nm[2]);
    const Eigen::Vector3d m_c = m_o + (origin[p] - centre[p]).cross(f);
    const Eigen::Vector3d fp = rotation[p].transpose() * f, mp = rotation[p].transpose() * m_c;
    double* a = &d.analog[static_cast<std::size_t>(s) * na + 6 * p];
    for (int c = 0; c < 3; ++c) {
      a[c] = fp[c];
      a[3 + c] = mp[c] * 1000.0;  // N mm
    }
    filled[static_cast<std::size_t>(s) * nplates + p] = 1;
  }
  for (std::size_t k = 0; k < (nplates > 0 ? filled.size() : 0); ++k)
    summary->samples_missing += filled[k] ? 0 : 1;

  for (const store::Event& e : db->ListEvents(trial.spec.session_id)) {
    if (e.trial_id != trial_id || e.kind == model::EventKindName(model::EventKind::kC3dImport)) continue;
    c3d::Event ev;
    ev.time_s = 1e-6 * static_cast<double>(e.utime - u0);
    const bool from_c3d = e.kind == model::EventKindName(model::EventKind::kC3dEvent);
    const nlohmann::json j = from_c3d ? nlohmann::json::parse(e.detail, nullptr, false) : nlohmann::json();
    if (j.is_object() && j.value("label", nlohmann::json()).is_string() &&
        j.value("context", nlohmann::json()).is_string()) {
      ev.context = j["context"].get<std::string>();
      ev.label = j["label"].get<std::string>();
    } else {
      ev.context = "slbalance";
      ev.label = e.kind;
    }
    d.events.push_back(ev);
  }
  summary->frames = d.num_frames;
  summary->points = np;
  summary->plates = nplates;
  summary->analog_per_frame = d.analog_per_frame;
  summary->events = static_cast<int>(d.events.size());
  summary->point_rate_hz = d.point_rate_hz;
  return d;
}

C3dExportSummary ExportTrialC3d(store::Database* db, std::int64_t trial_id, const std::string& out_path) {
  C3dExportSummary summary;
  const std::filesystem::path out(out_path);
  CheckOutputFolder(out.has_parent_path() ? out.parent_path() : std::filesystem::path("."));
  const c3d::C3dWriteData d = TrialC3dData(db, trial_id, &summary);
  c3d::WriteC3d(out_path, d);  // through FileWriter: a link at out_path is refused
  return summary;
}

}  // namespace slb::analysis
