#include "ingest/c3d_import.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "analysis/io/c3d/c3d_reader.h"
#include "analysis/io/c3d/force_plates.h"
#include "comm/plausible.h"
#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"
#include "lab/record.h"
#include "model/force_plate.h"
#include "model/marker_set.h"
#include "store/sample_io.h"

namespace slb::ingest {
namespace {

namespace c3d = analysis::c3d;
constexpr long kRowsPerCommit = 20000;  // batched transactions, as the LCM importer
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// "+x", "-y", "z" -> the signed unit vector of that file axis; false for another text.
bool Axis(const std::string& text, Eigen::Vector3d* v) {
  std::string a = text;
  double sign = 1.0;
  if (!a.empty() && (a[0] == '+' || a[0] == '-')) {
    sign = a[0] == '-' ? -1.0 : 1.0;
    a = a.substr(1);
  }
  if (a != "x" && a != "y" && a != "z") return false;
  v->setZero();
  (*v)(a[0] - 'x') = sign;
  return true;
}

// One file, read and checked, with everything the rows need.
struct Prepared {
  std::string file;
  c3d::C3dFile c3d;
  std::vector<c3d::ForcePlate> plates;                           // computable ones only
  std::vector<bool> negate;                                      // per entry of `plates`
  std::vector<std::string> names;                                // stored marker name per file point
  std::vector<std::pair<std::string, std::vector<int>>> mapped;  // set marker -> file point indices
  std::vector<std::string> warnings;
};

// The live recorder's bounds (comm/plausible.h, one definition): a file whose points or plates
// cannot be measurements of a lab, or that holds no sample at all, is refused before anything is
// written, naming the file, the frame (or analog sample), the point or plate and the value.
void CheckPlausible(const Prepared& p, const Eigen::Matrix3d& rot) {
  const c3d::C3dFile& f = p.c3d;
  const comm::PlausibleBounds bounds;
  std::string why;
  const double duration_s = f.num_frames / f.point_rate_hz;
  if (!comm::PlausibleDuration(duration_s, bounds, &why)) {
    throw Error(p.file + ": " + std::to_string(f.num_frames) + " frames at " + std::to_string(f.point_rate_hz) +
                " Hz: " + why + " (at most " + std::to_string(bounds.trial_s) + " s); refusing the file");
  }
  if (f.num_points == 0 && p.plates.empty()) {
    throw Error(p.file + ": no samples to import (0 points and no computable force plate); refusing the file");
  }
  model::MarkerFrame one(1);
  for (int k = 0; k < f.num_frames; ++k) {
    for (int pt = 0; pt < f.num_points; ++pt) {
      if (!f.Valid(k, pt)) continue;
      one.position.col(0) = rot * f.Point(k, pt);
      one.occluded[0] = 0;
      if (!comm::PlausibleMarkers(one, bounds, &why)) {
        throw Error(p.file + ": frame " + std::to_string(f.first_frame + k) + ", point '" + f.point_labels[pt] +
                    "': " + why.substr(0, why.find(" of marker")) + " " + why.substr(why.rfind(' ') + 1) +
                    " is outside the lab (|x|, |y| <= " + std::to_string(bounds.lab_half_width_m) +
                    " m, z in [-0.5, " + std::to_string(bounds.lab_height_m) +
                    "] m, comm/plausible.h): not a measurement; refusing the file");
      }
    }
  }
  const int ns = f.num_analog_samples();
  for (const c3d::ForcePlate& plate : p.plates) {
    for (int s = 0; s < ns; ++s) {
      const c3d::PlateSample w = c3d::ComputePlateSample(plate, &f.analog[static_cast<std::size_t>(s) * f.num_analog]);
      model::PlateReading r;
      r.force_n = rot * w.force_n;
      r.moment_nm = rot * w.moment_nm;
      r.origin_m = rot * plate.centre_m;
      if (!comm::PlausiblePlate(r, bounds, &why)) {
        throw Error(p.file + ": plate " + std::to_string(plate.index) + ", analog sample " + std::to_string(s) + ": " +
                    why + " (comm/plausible.h): not a measurement; refusing the file");
      }
    }
  }
}

Prepared Prepare(const std::string& file, const C3dImportOptions& options, const Eigen::Matrix3d& rot) {
  Prepared p;
  p.file = file;
  p.c3d = c3d::ReadC3d(file);
  const c3d::C3dFile& f = p.c3d;
  if (f.cut_at_byte >= 0 && !options.partial)
    throw Error(file + ": cut short at byte " + std::to_string(f.cut_at_byte) + " (" + std::to_string(f.num_frames) +
                " whole frames of those its header claims); nothing imported (--partial imports the frames "
                "present as an incomplete trial)");
  if (f.num_frames <= 0 || !(f.point_rate_hz > 0)) throw Error(file + ": no frames to import");
  p.warnings = f.warnings;
  for (c3d::ForcePlate& plate : c3d::ReadForcePlates(f, false, &p.warnings)) {
    if (plate.computable) {
      p.plates.push_back(plate);
    } else {
      p.warnings.push_back("plate " + std::to_string(plate.index) + " left out: " + plate.problem);
    }
  }
  CheckPlausible(p, rot);
  if (p.plates.size() > static_cast<std::size_t>(model::kMaxPlates))
    p.warnings.push_back(std::to_string(p.plates.size()) + " plates stored; the trial metrics use at most " +
                         std::to_string(model::kMaxPlates) + " (slb report refuses the trial)");

  // Stored names: the labels, repeats made unique.
  std::map<std::string, int> seen;
  for (const std::string& label : f.point_labels) {
    const int n = ++seen[label];
    p.names.push_back(n == 1 ? label : label + "#" + std::to_string(n));
    if (n > 1) p.warnings.push_back("label '" + label + "' repeated: stored as '" + p.names.back() + "'");
  }
  if (options.map) {
    for (const auto& [target, labels] : options.map->markers) {
      std::vector<int> idx;
      for (const std::string& l : labels) {
        const auto it = std::find(f.point_labels.begin(), f.point_labels.end(), l);
        if (it == f.point_labels.end())
          throw Error(options.map->source + ": markers." + target + ": label '" + l + "' is not in " + file +
                      " (" + std::to_string(f.num_points) + " points; slb c3d info lists them)");
        idx.push_back(static_cast<int>(it - f.point_labels.begin()));
      }
      const auto same = std::find(p.names.begin(), p.names.end(), target);
      if (same != p.names.end() && !(labels.size() == 1 && labels[0] == target))
        throw Error(options.map->source + ": markers." + target + ": " + file + " has a point labelled '" +
                    target + "' itself; map it as " + target + " = [\"" + target + "\"] or not at all");
      if (same == p.names.end()) p.mapped.emplace_back(target, idx);
    }
  }

  // Plates: the force a body exerts on a plate points into it, along +z_p (the plate's z axis points
  // into the plate when its corners are numbered as the C3D manual draws them: force_plates.h).
  const Eigen::Vector3d up = rot.transpose() * Eigen::Vector3d::UnitZ();  // world up in file axes
  const int ns = f.num_analog_samples();
  for (const c3d::ForcePlate& plate : p.plates) {
    const Eigen::Vector3d into = plate.rotation.col(2);
    double extreme = 0.0;
    for (int s = 0; s < ns; ++s) {
      const c3d::PlateSample w =
          c3d::ComputePlateSample(plate, &f.analog[static_cast<std::size_t>(s) * f.num_analog]);
      const double fn = w.force_n.dot(into);
      if (std::isfinite(fn) && std::abs(fn) > std::abs(extreme)) extreme = fn;
    }
    const std::string name = "plate " + std::to_string(plate.index);
    const double tilt = std::acos(std::min(1.0, std::abs(into.dot(up))));
    if (tilt > 2.0 * M_PI / 180.0)
      p.warnings.push_back(
          name + ": its normal is " + std::to_string(tilt * 180 / M_PI) +
          " deg from the world's vertical (the store's CoP formula assumes level plates): give the "
          "map a [frame] whose z is the file's up axis");
    p.negate.push_back(extreme < 0.0);
    if (extreme < 0.0)
      p.warnings.push_back(
          name + ": its largest normal force (" + std::to_string(-extreme) +
          " N) points out of the plate: the file gives the reaction on the body; stored negated (the "
          "force on the plate)");
  }
  return p;
}

// The participant's trials of (task, condition), over all sessions.
int StoredRepetitions(store::Database* db, const std::string& participant, model::Task task,
                      model::Condition condition) {
  int max_rep = 0;
  for (const store::Session& s : db->ListSessions(participant))
    for (const store::Trial& t : db->ListTrials(s.id))
      if (t.spec.task == task && t.spec.condition == condition)
        max_rep = std::max(max_rep, t.spec.repetition);
  return max_rep;
}

std::int64_t Us(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e6)); }

class TrialWriter {
 public:
  TrialWriter(store::Database* db, C3dTrialImport* out) : out_(out), writer_(db) {}
  template <typename Row>
  void Insert(const Row& row, long* counter) {
    if (!writer_.Insert(row)) {
      ++out_->rejected_rows;
    } else {
      ++*counter;
    }
    if (++rows_ >= kRowsPerCommit) {
      writer_.Commit();
      rows_ = 0;
    }
  }
  void Finish() { writer_.Finish(); }

 private:
  C3dTrialImport* out_;
  store::SampleWriter writer_;
  long rows_{0};
};

}  // namespace

namespace {

// The fields of a C3D map file (data/markersets/c3d_map_*.toml), declared once
// (common/config_fields.h); the marker set it names is read between the fields, for the markers'
// rule.
template <class Archive>
void Visit(Archive* a, C3dMap* map) {
  a->Visit("marker_set", &map->marker_set, {.optional = true});
  a->Table("frame",
           [&](auto* t) {
             // Each world axis is a signed file axis; together a rotation.
             Eigen::Matrix3d r = Eigen::Matrix3d::Zero();
             for (int k = 0; k < 3; ++k) {
               const char* key[3] = {"x", "y", "z"};
               std::string text;
               if (!t->Visit(key[k], &text)) continue;
               Eigen::Vector3d axis;
               t->Check(key[k], Axis(text, &axis),
                        "'" + text + "': expected a file axis +x, -x, +y, -y, +z or -z");
               if (t->ok()) r.row(k) = axis.transpose();
             }
             t->Check("z", std::abs(r.determinant() - 1.0) <= 1e-9,
                      "the three axes must be distinct and right-handed (a rotation); got a determinant of " +
                          std::to_string(r.determinant()));
             if (t->ok()) map->world_from_file = r;
           },
           {.optional = true});
  if (!a->ok()) return;
  const model::MarkerSet set = model::LoadMarkerSet(DataDir() / map->marker_set);
  a->Table("markers",
           [&](auto* t) {
             for (const std::string& key : t->Keys()) {
               std::vector<std::string> labels;
               t->Visit(key, &labels);
               t->Check(key, set.Index(key) >= 0, "'" + key + "' is not a marker of " + map->marker_set);
               t->Check(key, !labels.empty(), "expected at least one file label");
               if (t->ok()) map->markers.emplace_back(key, std::move(labels));
             }
           },
           {.optional = true});
}

}  // namespace

C3dMap LoadC3dMap(const std::filesystem::path& path) {
  const DataFile file = DataFile::Load(path);
  C3dMap map;
  map.source = path.string();
  ReadFields(file, [&](FieldReader* a) { Visit(a, &map); });
  return map;
}

// The import's writes, inside ImportC3dFiles' one transaction.
static void WriteImport(const std::vector<std::string>& files, std::vector<Prepared>& prepared,
                        store::Database* db, const C3dImportOptions& options, const Eigen::Matrix3d& rot,
                        C3dImportSummary* out_summary);

C3dImportSummary ImportC3dFiles(const std::vector<std::string>& files, store::Database* db,
                                const C3dImportOptions& options) {
  if (files.empty()) throw Error("no C3D file to import");
  if (!db->GetParticipant(options.participant))
    throw Error(db->path() + ": no participant '" + options.participant +
                "' (add it first: slb participant add --db " + db->path() + " --id " + options.participant +
                " --height M --mass KG)");
  const Eigen::Matrix3d rot = options.map ? options.map->world_from_file : Eigen::Matrix3d::Identity();
  std::vector<Prepared> prepared;
  for (const std::string& f : files) prepared.push_back(Prepare(f, options, rot));

  // One transaction for the whole import (a full disk or any failure halfway keeps none of it: no
  // empty session, no running trial; the files are untouched, so it can be run again).
  C3dImportSummary summary;
  try {
    db->InOneTransaction([&] { WriteImport(files, prepared, db, options, rot, &summary); });
  } catch (const Error& e) {
    const std::string what = std::string(e.what()) + " (nothing of the import was kept)";
    if (e.exit_code() == kExitEnvironment) throw EnvironmentError(what);
    throw Error(what);
  }
  return summary;
}

static void WriteImport(const std::vector<std::string>& files, std::vector<Prepared>& prepared,
                        store::Database* db, const C3dImportOptions& options, const Eigen::Matrix3d& rot,
                        C3dImportSummary* out_summary) {
  C3dImportSummary& summary = *out_summary;
  store::SessionInfo info;
  info.participant_id = options.participant;
  info.protocol_name = options.protocol_name;
  info.software_version = options.software_version;
  info.lab_backend = "c3d";
  summary.session_id = db->CreateSession(info);
  db->AddEvent(
      summary.session_id, std::nullopt, 0, model::EventKind::kC3dImport,
      std::to_string(files.size()) + " file(s)" + (options.map ? ", map " + options.map->source : ""));
  int repetition = StoredRepetitions(db, options.participant, options.task, options.condition);
  std::map<std::string, std::int64_t> marker_ids;
  const auto marker_id = [&](const std::string& name) {
    auto it = marker_ids.find(name);
    if (it == marker_ids.end()) it = marker_ids.emplace(name, db->MarkerId(name)).first;
    return it->second;
  };

  std::int64_t t0 = 0;
  for (std::size_t i = 0; i < prepared.size(); ++i) {
    Prepared& p = prepared[i];
    const c3d::C3dFile& f = p.c3d;
    C3dTrialImport out;
    out.file = p.file;
    out.frames = f.num_frames;
    out.point_rate_hz = f.point_rate_hz;
    out.analog_rate_hz = f.analog_rate_hz;
    out.warnings = p.warnings;
    const auto frame_us = [&](int k) { return t0 + Us((f.first_frame + k) / f.point_rate_hz); };
    const std::int64_t start = frame_us(0);

    store::TrialSpec spec;
    spec.session_id = summary.session_id;
    spec.idx = static_cast<int>(i);
    spec.task = options.task;
    spec.condition = options.condition;
    spec.repetition = ++repetition;
    spec.start_utime = start;
    out.trial_id = db->StartTrial(spec);
    db->AddEvent(summary.session_id, out.trial_id, start, model::EventKind::kTrialStart,
                 std::string(model::TaskName(options.task)) + " " + std::string(model::ConditionName(options.condition)) +
                     " " + std::to_string(spec.repetition) + " (c3d " + p.file + ")");
    std::vector<std::int64_t> ids;
    for (const std::string& n : p.names) ids.push_back(marker_id(n));
    std::vector<std::int64_t> mapped_ids;
    for (const auto& m : p.mapped) mapped_ids.push_back(marker_id(m.first));

    std::int64_t last = start;
    {
      TrialWriter w(db, &out);
      store::MocapSample m;
      m.trial_id = out.trial_id;
      for (int k = 0; k < f.num_frames; ++k) {
        m.utime = frame_us(k);
        m.frame = f.first_frame + k;
        last = std::max(last, m.utime);
        const auto put = [&](std::int64_t id, bool valid, const Eigen::Vector3d& x) {
          m.marker_id = id;
          m.occluded = !valid || !x.allFinite();
          const Eigen::Vector3d wx = rot * x;
          for (int c = 0; c < 3; ++c) m.position_m[c] = m.occluded ? kNaN : wx[c];
          if (m.occluded) ++out.occluded_rows;
          w.Insert(m, &out.marker_rows);
        };
        for (int pt = 0; pt < f.num_points; ++pt) put(ids[pt], f.Valid(k, pt), f.Point(k, pt));
        for (std::size_t j = 0; j < p.mapped.size(); ++j) {
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          bool valid = true;
          for (const int pt : p.mapped[j].second) {
            valid = valid && f.Valid(k, pt);
            mean += f.Point(k, pt);
          }
          put(mapped_ids[j], valid, mean / static_cast<double>(p.mapped[j].second.size()));
        }
      }
      const int ns = f.num_analog_samples();
      const long first_sample = static_cast<long>(f.first_frame) * f.analog_per_frame;
      for (std::size_t q = 0; q < p.plates.size(); ++q) {
        const c3d::ForcePlate& plate = p.plates[q];
        const double sign = p.negate[q] ? -1.0 : 1.0;
        for (int s = 0; s < ns; ++s) {
          const c3d::PlateSample ps =
              c3d::ComputePlateSample(plate, &f.analog[static_cast<std::size_t>(s) * f.num_analog]);
          model::PlateReading r;  // in the store's sign: the force on the plate, about the surface centre
          r.force_n = sign * (rot * ps.force_n);
          r.moment_nm = sign * (rot * ps.moment_nm);
          r.origin_m = rot * plate.centre_m;
          const std::int64_t u = t0 + Us((first_sample + s) / f.analog_rate_hz);
          last = std::max(last, u);
          w.Insert(lab::PlateSample(out.trial_id, u, plate.index, r), &out.plate_rows);
        }
      }
      w.Finish();
    }
    out.plates = static_cast<int>(p.plates.size());
    for (const c3d::Event& e : f.events) {
      if (!std::isfinite(e.time_s)) continue;
      db->AddEvent(summary.session_id, out.trial_id, t0 + Us(e.time_s), model::EventKind::kC3dEvent,
                   nlohmann::json({{"context", e.context}, {"label", e.label}}).dump());
      ++out.events;
    }
    nlohmann::json detail = {{"file", p.file}, {"plates", nlohmann::json::array()}};
    for (const c3d::ForcePlate& plate : p.plates) {
      nlohmann::json corners = nlohmann::json::array();
      for (const Eigen::Vector3d& c : plate.corners_m) {
        const Eigen::Vector3d wc = rot * c;
        corners.push_back({wc.x(), wc.y(), wc.z()});
      }
      detail["plates"].push_back({{"plate", plate.index}, {"type", plate.type}, {"corners_m", corners}});
    }
    db->AddEvent(summary.session_id, out.trial_id, start, model::EventKind::kC3dImport, detail.dump());
    const double duration_s = f.num_frames / f.point_rate_hz;
    if (f.cut_at_byte >= 0) {  // --partial: the frames present, never a completed trial
      db->AddEvent(summary.session_id, out.trial_id, last, model::StopReason::kFault,
                   p.file + " cut short at byte " + std::to_string(f.cut_at_byte) + ": " +
                       std::to_string(f.num_frames) + " frames imported");
      db->FinishTrial(out.trial_id, model::TrialStatus::kIncomplete, model::StopReason::kFault, duration_s);
    } else {
      db->FinishTrial(out.trial_id, model::TrialStatus::kCompleted, std::nullopt, duration_s);
    }
    summary.trials.push_back(std::move(out));
    t0 = (last / 1'000'000 + 2) * 1'000'000;  // the last sample + 1 s, rounded up to a whole second
  }
  db->EndSession(summary.session_id);
}

}  // namespace slb::ingest
