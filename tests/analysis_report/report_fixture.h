// A small synthetic study database on disk for the report and CLI tests: 4 participants x 2 tasks
// x 3 conditions x 2 repetitions (by default) (HOnly without, NoComp/Comp with the backpack and arms at home),
// trunk tilts that differ by participant and condition, and a varying horizontal force so that
// the GRF ellipses can be fitted.
#pragma once

#include <filesystem>
#include <random>
#include <string>

#include "analysis/metrics/trial_metrics.h"
#include "tests/analysis_metrics/synthetic_study.h"

namespace slb::testing {

/// A fresh folder under the system temp dir, removed on destruction.
class ScratchDir {
 public:
  ScratchDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("slb_report_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Participant p (0-based) of the small study: id, height [m] and mass [kg].
struct SmallStudyParticipant {
  std::string id;
  double height_m{0.0};
  double mass_kg{0.0};
};
inline SmallStudyParticipant SmallParticipant(int p) {
  return {"P0" + std::to_string(p + 1), 1.65 + 0.05 * p, 60.0 + 5.0 * p};
}

/// The trial of participant p, task index t, condition index c (model::kTasks, kConditions) and
/// repetition rep (from 1): the trunk tilted by 0.1 + 0.03 p + 0.05 c + 0.01 rep + 0.02 t rad, the
/// backpack and arms (at home) worn in NoComp and Comp, both plates' CoP offset by
/// (0.01 c + 0.004 p, 0.002 rep - 0.003 t) m, a varying horizontal force on plate 0.
inline SyntheticTrial SmallStudyTrial(int p, int t, int c, int rep, int frames,
                                      const analysis::StudyModels& models) {
  SyntheticTrial trial;
  trial.task = model::kTasks[t];
  trial.condition = model::kConditions[c];
  trial.repetition = rep;
  trial.frames = frames;
  trial.tilt_rad = 0.1 + 0.03 * p + 0.05 * c + 0.01 * rep + 0.02 * t;
  trial.with_backpack = c > 0;
  for (int a = 0; a < 2; ++a) {
    trial.q0[a] = Eigen::Map<const model::FullJoints>(models.backpack.arms[a].home_rad.data());
  }
  const double phase = 0.7 * p + c;
  trial.grf_of_frame = [phase](int f) {
    return model::Vec2(10.0 * std::sin(0.11 * f + phase), 4.0 * std::cos(0.07 * f + 2.0 * phase));
  };
  for (auto& plate : trial.plates)
    plate.cop_offset = model::Vec2(0.01 * c + 0.004 * p, 0.002 * rep - 0.003 * t);
  return trial;
}

/// Writes the study to `db_path` (created) and closes it.
inline void WriteSmallStudy(const std::string& db_path, int participants = 4, int frames = 120, int repetitions = 2) {
  const analysis::StudyModels models = analysis::LoadStudyModels(analysis::MetricsParams{});
  store::Database db(db_path);
  for (int p = 0; p < participants; ++p) {
    const SmallStudyParticipant who = SmallParticipant(p);
    const std::int64_t session = AddParticipantSession(&db, who.id, who.height_m, who.mass_kg);
    int idx = 0;
    for (int t = 0; t < 2; ++t) {
      for (int c = 0; c < 3; ++c) {
        for (int rep = 1; rep <= repetitions; ++rep) {
          SyntheticTrial trial = SmallStudyTrial(p, t, c, rep, frames, models);
          trial.start_utime = 1'000'000 + 20'000'000LL * idx;
          WriteTrial(&db, session, idx++, trial, models.marker_set, models.backpack);
        }
      }
    }
  }
}

}  // namespace slb::testing
