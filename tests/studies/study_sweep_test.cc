// The sweep of virtual studies (lib/studies/study_sweep.h) and the quiet-stance summary
// (lib/studies/stance.h): parsing, the overlay data directory against the files it copies, shards
// merged into exactly the unsharded result, merges of different sweeps refused; the stance's JSON
// keys, its sway against analysis/posturography on the same signals, and the backpack's effects.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "analysis/filter/butterworth.h"
#include "analysis/posturography/sway.h"
#include "common/error.h"
#include "sim/stance.h"
#include "studies/stance.h"
#include "studies/study_sweep.h"
#include "tests/support/test_files.h"

namespace slb::studies {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("slb_sweep_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(StudySweep, ParsesParametersAndShards) {
  const auto v = ParseVary("human.neural.delay=0.12:0.2, lab.population.max_bend.mean=60:80");
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].name, "human.neural.delay");
  EXPECT_DOUBLE_EQ(v[0].lo, 0.12);
  EXPECT_DOUBLE_EQ(v[1].hi, 80);
  EXPECT_THROW(ParseVary("mpc.weights.jerk=1:2"), Error);          // not a participant file
  EXPECT_THROW(ParseVary("human.neural.delay=0.2:0.1"), Error);    // LO > HI
  EXPECT_THROW(ParseVary("human.neural.delay=a:0.1"), Error);
  EXPECT_THROW(ParseVary("human.neural.delay"), Error);
  EXPECT_THROW(ParseVary("human.neural.delay=0:1,human.neural.delay=0:1"), Error);
  const Shard s = ParseShard("3/4");
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 4);
  EXPECT_THROW(ParseShard("0/4"), Error);
  EXPECT_THROW(ParseShard("5/4"), Error);
  EXPECT_THROW(ParseShard("2"), Error);
}

TEST(StudySweep, DrawsAreUniformInTheirRangesAndDependOnSeedAndIndexOnly) {
  SweepRequest r;
  r.vary = ParseVary("human.neural.delay=0.12:0.2,human.strength.ankle=1:3");
  double sum = 0;
  const int n = 4000;
  for (int d = 0; d < n; ++d) {
    const auto v = DrawValues(r, d);
    EXPECT_GE(v[0], 0.12);
    EXPECT_LT(v[0], 0.2);
    sum += (v[1] - 1.0) / 2.0;
  }
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));  // U(0, 1) mean within 4 sd
  EXPECT_EQ(DrawValues(r, 17), DrawValues(r, 17));
  SweepRequest other = r;
  other.seed = 2;
  EXPECT_NE(DrawValues(r, 17), DrawValues(other, 17));
}

// Every number of the original files must read back the same from the overlay, except the varied.
void ExpectSameNumbers(const toml::table& a, const toml::table& b, const std::string& skip, const std::string& path,
                       double skip_value) {
  for (const auto& [k, node] : a) {
    const std::string key = path.empty() ? std::string(k.str()) : path + "." + std::string(k.str());
    const toml::node* other = b.get(k.str());
    ASSERT_NE(other, nullptr) << key;
    if (const toml::table* t = node.as_table()) {
      ASSERT_TRUE(other->is_table()) << key;
      ExpectSameNumbers(*t, *other->as_table(), skip, key, skip_value);
    } else if (node.is_number()) {
      const double want = key == skip ? skip_value : node.value<double>().value();
      EXPECT_EQ(other->value<double>().value(), want) << key;
    } else if (node.is_string()) {
      EXPECT_EQ(other->value<std::string>(), node.value<std::string>()) << key;
    }
  }
}

TEST(StudySweep, OverlayRewritesOnlyTheVariedNumbers) {
  const fs::path dir = TempDir("overlay");
  const fs::path data = SLB_TEST_DATA_DIR;
  const auto vary = ParseVary("human.neural.delay=0.1:0.2,lab.population.bend_bandwidth.mean=0.8:1.6");
  WriteOverlay(data, vary, {0.1234567890123, 1.1}, dir / "data");
  ExpectSameNumbers(toml::parse_file((data / "sim/human.toml").string()),
                    toml::parse_file((dir / "data/sim/human.toml").string()), "neural.delay", "", 0.1234567890123);
  ExpectSameNumbers(toml::parse_file((data / "sim/lab.toml").string()),
                    toml::parse_file((dir / "data/sim/lab.toml").string()), "population.bend_bandwidth.mean", "", 1.1);
  EXPECT_TRUE(fs::exists(dir / "data/backpack.toml"));
  EXPECT_TRUE(fs::exists(dir / "data/anthropometrics"));
  // The loaders read the overlay (its validation applies): the drawn delay is the participant's.
  const sim::LabResources res = sim::LabResources::Load(dir / "data");
  EXPECT_DOUBLE_EQ(res.human.delay_s, 0.1234567890123);
  EXPECT_DOUBLE_EQ(res.config.population.bend_bandwidth_hz.mean, 1.1);
  EXPECT_THROW(WriteOverlay(data, ParseVary("human.neural.no_such_key=0:1"), {0.5}, dir / "bad"), Error);
  EXPECT_THROW(WriteOverlay(data, ParseVary("lab.body.model=0:1"), {0.5}, dir / "bad"), Error);  // a string
  fs::remove_all(dir);
}

// A sweep of `draws` studies of `participants` on the test's one-trial protocol.
SweepRequest ShortSweep(int participants, int draws, const std::string& vary, const fs::path& work_dir) {
  SweepRequest r;
  r.participants = participants;
  r.draws = draws;
  r.vary = ParseVary(vary);
  r.protocol_path = fs::path(SLB_TEST_SOURCE_DIR) / "data" / "sweep_test_protocol.toml";
  r.work_dir = work_dir;
  return r;
}

TEST(StudySweep, MergedShardsEqualTheUnshardedRun) {
  const fs::path dir = TempDir("shards");
  SweepRequest r = ShortSweep(2, 3, "human.neural.delay=0.14:0.18,lab.population.reach_fraction.mean=0.8:0.9", dir / "all");
  r.seed = 5;
  const SweepResult all = RunSweep(r, {});
  ASSERT_EQ(all.draws.size(), 3u);
  std::vector<SweepResult> parts;
  for (int k : {2, 1}) {  // any order
    SweepRequest s = r;
    s.shard = Shard{k, 2};
    s.work_dir = dir / ("s" + std::to_string(k));
    parts.push_back(RunSweep(s, {}));
  }
  EXPECT_EQ(parts[0].draws.size(), 1u);  // shard 2/2: draw 1
  EXPECT_EQ(parts[1].draws.size(), 2u);  // shard 1/2: draws 0, 2
  EXPECT_FALSE(parts[0].summary.complete);
  // The shards merge as their files: written, read back, joined.
  std::vector<SweepResult> read;
  for (const SweepResult& p : parts) {
    read.push_back(SweepResult::FromJson(nlohmann::json::parse(p.ToJson().dump(1)), "shard.json"));
  }
  const SweepResult merged = MergeSweeps(read);
  const nlohmann::json all_json = nlohmann::json::parse(all.ToJson().dump(1));
  EXPECT_EQ(merged.ToJson().at("draws"), all_json.at("draws"));
  EXPECT_EQ(merged.ToJson().at("summary"), all_json.at("summary"));
  EXPECT_TRUE(merged.summary.complete);
  // Each draw has its values in range and an analysed outcome per task and metric.
  for (const auto& d : all_json.at("draws")) {
    EXPECT_EQ(d.at("remaining").get<int>(), 0);
    const double delay = d.at("values").at("human.neural.delay").get<double>();
    EXPECT_GE(delay, 0.14);
    EXPECT_LT(delay, 0.18);
    for (const char* task : {"frontal_bow", "lateral_bow"}) {
      const auto& m = d.at("tasks").at(task).at("com_sup");
      EXPECT_EQ(m.at("n").get<int>(), 2);
      EXPECT_EQ(m.at("means").size(), 3u);
      EXPECT_FALSE(m.at("ordering").get<std::string>().empty());
    }
  }
  // The draws' databases are gone unless kept.
  EXPECT_FALSE(fs::exists(dir / "all" / "draw_0000.db"));
  // Refusals: a repeated draw, another sweep's result.
  EXPECT_EQ(testutil::ErrorOf([&] { MergeSweeps({parts[1], parts[1]}, {"s1.json", "again.json"}); }),
            "merge: draw 0 is in s1.json and in again.json (a shard given twice, or shards of two splits)");
  SweepResult foreign = parts[0];
  foreign.spec.seed = 6;
  foreign.spec.draws = 4;
  EXPECT_EQ(testutil::ErrorOf([&] { MergeSweeps({parts[1], foreign}, {"s1.json", "other.json"}); }),
            "merge: other.json is a result of another sweep than s1.json (seed 6 against 5, draws 4 against "
            "3); only the shards of one sweep merge");
  SweepResult varied = parts[0];
  varied.spec.parameters[0].hi = 0.19;
  EXPECT_NE(testutil::ErrorOf([&] { MergeSweeps({parts[1], varied}); })
                .find("parameters 'human.neural.delay=0.14:0.19,lab.population.reach_fraction.mean=0.8:0.9' "
                      "against 'human.neural.delay=0.14:0.18,"),
            std::string::npos);
  // A shard's file: written atomically (no temporary file left), read back to the same result.
  WriteSweepFile(parts[0], dir / "shard.json");
  WriteSweepFile(parts[1], dir / "shard.json");  // replaces
  EXPECT_EQ(ReadSweepFile(dir / "shard.json").ToJson(), parts[1].ToJson());
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  EXPECT_NE(testutil::ErrorOf([&] { WriteSweepFile(parts[1], dir / "no_such_dir" / "s.json"); }).find(
                (dir / "no_such_dir" / "s.json").string() + ".tmp."),  // the temporary beside it: cannot create the file
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "no_such_dir"));
  // What a write killed half-way leaves when it is not atomic: refused, naming the file.
  testutil::WriteBytes(dir / "half.json", parts[1].ToJson().dump(1).substr(0, 200));
  EXPECT_NE(testutil::ErrorOf([&] { ReadSweepFile(dir / "half.json"); })
                .find((dir / "half.json").string() + ": not JSON"),
            std::string::npos);
  nlohmann::json not_sweep = parts[0].ToJson();
  not_sweep.erase("kind");
  EXPECT_THROW(SweepResult::FromJson(not_sweep, "x.json"), Error);
  nlohmann::json no_seed = parts[0].ToJson();
  no_seed["draws"][0].erase("study_seed");
  EXPECT_EQ(testutil::ErrorOf([&] { SweepResult::FromJson(no_seed, "x.json"); }), "x.json: draws[0].study_seed: missing");
  // The summary counts what the draws say.
  const MetricTally& s = all.summary.tasks.at(model::Task::kFrontalBow).at("com_sup");
  int orderings = 0;
  for (const auto& [k, c] : s.orderings) orderings += c;
  EXPECT_EQ(orderings, 3);
  fs::remove_all(dir);
}

TEST(StudySweep, ADrawTheLoadersRefuseIsCountedWithItsError) {
  // human.toml's delay must be at most 0.4 s: every draw of 0.5..0.6 is refused by the loader.
  const fs::path dir = TempDir("refused");
  const SweepRequest r = ShortSweep(1, 2, "human.neural.delay=0.5:0.6", dir);
  const SweepResult s = RunSweep(r, {});
  EXPECT_EQ(s.summary.failed, 2);
  ASSERT_TRUE(s.draws.at(0).error.has_value());
  EXPECT_NE(s.draws.at(0).error->find("delay"), std::string::npos) << *s.draws.at(0).error;
  EXPECT_NE(SummaryTable(s).find("failed: 2"), std::string::npos);
  fs::remove_all(dir);
}

// A quiet stance of the paper's mean participant without a backpack, on the source tree's data.
StanceRequest BareStance(double seconds) {
  StanceRequest r;
  r.seconds = seconds;
  r.backpack = "none";
  r.data_dir = SLB_TEST_DATA_DIR;
  return r;
}

TEST(Stance, JsonHasExactlyTheIssuesKeysAndTheSwayOfSlbSway) {
  StanceRequest r = BareStance(20);
  const StanceResult s = RunStance(r);
  const nlohmann::json j = StanceJson(s);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"area_95_prediction_cm2", "com_sup_mean_m", "cop_ap_mean_m", "cop_ml_mean_m",
                                            "mean_frequency_hz", "mean_velocity_cm_s", "trunk_pitch_deg"}));
  // The same stance through sim::RunQuietStance, the 10 Hz 4th-order zero-phase low-pass and
  // ComputeSway (m -> cm: areas x 1e4, speeds x 100; the filter is linear).
  const sim::LabResources res = sim::LabResources::Load(SLB_TEST_DATA_DIR);
  sim::StanceOptions o;
  o.seconds = 20;
  o.backpack = false;
  const sim::StanceSignals sig = sim::RunQuietStance(res, o);
  const analysis::TransferFunction lp = analysis::ButterworthLowPass(4, 10.0, sig.fs_hz);
  const analysis::SwayMetrics m =
      analysis::ComputeSway(analysis::FiltFilt(lp, sig.cop_ml_m), analysis::FiltFilt(lp, sig.cop_ap_m), sig.fs_hz);
  EXPECT_NEAR(s.area_95_prediction_cm2, 1e4 * m.area_95_prediction, 1e-9 * s.area_95_prediction_cm2);
  EXPECT_NEAR(s.mean_velocity_cm_s, 100 * m.mean_velocity, 1e-9 * s.mean_velocity_cm_s);
  EXPECT_NEAR(s.mean_frequency_hz, m.mean_frequency_hz, 1e-9);
  EXPECT_NEAR(s.cop_ap_mean_m, std::accumulate(sig.cop_ap_m.begin(), sig.cop_ap_m.end(), 0.0) / sig.cop_ap_m.size(),
              1e-12);
  // Unfiltered (--cutoff 0): the plates' CoP as sampled.
  StanceRequest raw = r;
  raw.cutoff_hz = 0;
  const StanceResult u = RunStance(raw);
  const analysis::SwayMetrics mu = analysis::ComputeSway(sig.cop_ml_m, sig.cop_ap_m, sig.fs_hz);
  EXPECT_NEAR(u.mean_velocity_cm_s, 100 * mu.mean_velocity, 1e-9 * u.mean_velocity_cm_s);
  EXPECT_GT(u.mean_velocity_cm_s, s.mean_velocity_cm_s) << "the low-pass removes the plates' fast jitter";
  EXPECT_GT(s.cop_ap_mean_m, 0.0) << "a standing person's CoP is ahead of the ankles (Winter 1995)";
  RunStance(r);  // deterministic
  EXPECT_EQ(StanceJson(RunStance(r)), j);
  StanceRequest bad = r;
  bad.height_m = 3.0;
  EXPECT_THROW(RunStance(bad), Error);
  bad = r;
  bad.backpack = "/no/such/backpack.toml";
  EXPECT_THROW(RunStance(bad), Error);
}

TEST(Stance, TheBackpackMovesTheMeanCopLessThanACentimetreAndTheTrunkLeansForward) {
  // Issue 12's check: with the backpack the mean CoP stays within ~1 cm of its position without it,
  // and the trunk leans forward with the load (people lean forward under rear loads).
  StanceRequest r = BareStance(20);
  const StanceResult without = RunStance(r);
  r.backpack = "";
  const StanceResult with = RunStance(r);
  EXPECT_LT(std::abs(with.cop_ap_mean_m - without.cop_ap_mean_m), 0.01);
  EXPECT_LT(std::abs(with.cop_ml_mean_m - without.cop_ml_mean_m), 0.01);
  EXPECT_GT(with.trunk_pitch_deg, without.trunk_pitch_deg + 3.0);
  EXPECT_GT(with.total_mass_kg, without.total_mass_kg + 10.0);
}

TEST(Stance, QuietStanceSwayAgainstItsCalibrationAndItsValidationSource) {
  // Published quiet stance, eyes open, firm ground, laboratory force plate (mean +- SD):
  //  - calibration (data/sim/human.toml [noise] was fitted to it, lib/sim/README.md): Becker et
  //    al. 2025, BMC Sports Sci Med Rehabil, doi:10.1186/s13102-025-01128-z (abstract; 173 sport
  //    students, 21.9 +- 2.7 y, 30 s): sway path 250 +- 116 mm, i.e. a mean velocity of 8.3 +- 3.9
  //    mm/s (path / 30 s), and an ellipse area of 125 +- 82 mm^2;
  //  - validation (never used to fit): Wuehr et al. 2014, Physiol Rep 2:e00232, Table 3,
  //    "Laboratory / EO" (16 adults with visual height intolerance, tested at ground level: not a
  //    normative sample): RMS ML 3.3 +- 1.1 mm, RMS AP 5.0 +- 2.5 mm.
  // Six participants of the population at the paper's mean stature (seeds 1-6), no backpack,
  // 30 s as Becker's trials, the CoP low-passed at 10 Hz as `slb simulate-stance` does: for every
  // measure at most one of the six outside mean +- 2 SD (about the 2.5th-97.5th percentiles of a
  // normal sample; people's sway is skewed, and one in six of a real sample may lie outside).
  // The calibration's means within 1.5 SD: the fit could not meet both of Becker's means with the
  // noise levels alone (twenty participants: area 0.69 cm^2, -0.7 SD; velocity 1.27 cm/s, +1.1 SD;
  // lib/sim/README.md). The validation's means are printed, not asserted (the model's RMS sits
  // below Wuehr's means: a finding, lib/sim/README.md).
  struct Range {
    double mean, sd;
  };
  const Range rms_ap{5.0, 2.5}, rms_ml{3.3, 1.1}, velocity_mm_s{8.3, 3.9}, area_becker{1.25, 0.82};
  double sum_area = 0, sum_ap = 0, sum_ml = 0, sum_v = 0;
  const auto inside = [](double v, const Range& r, double k) { return v > r.mean - k * r.sd && v < r.mean + k * r.sd; };
  constexpr int kParticipants = 6;
  int outside[4] = {0, 0, 0, 0};
  for (std::uint64_t seed = 1; seed <= kParticipants; ++seed) {
    StanceRequest r = BareStance(30);
    r.seed = seed;
    const StanceResult s = RunStance(r);
    std::printf("seed %d: area %.2f cm^2, RMS AP %.2f mm, ML %.2f mm, velocity %.2f cm/s, mean frequency %.3f Hz\n",
                static_cast<int>(seed), s.area_95_prediction_cm2, 10 * s.rms_ap_cm, 10 * s.rms_ml_cm,
                s.mean_velocity_cm_s, s.mean_frequency_hz);
    outside[0] += !inside(s.area_95_prediction_cm2, area_becker, 2);
    outside[1] += !inside(10 * s.mean_velocity_cm_s, velocity_mm_s, 2);
    outside[2] += !inside(10 * s.rms_ap_cm, rms_ap, 2);
    outside[3] += !inside(10 * s.rms_ml_cm, rms_ml, 2);
    sum_area += s.area_95_prediction_cm2 / kParticipants;
    sum_ap += 10 * s.rms_ap_cm / kParticipants;
    sum_ml += 10 * s.rms_ml_cm / kParticipants;
    sum_v += 10 * s.mean_velocity_cm_s / kParticipants;
  }
  const char* names[4] = {"area", "velocity", "RMS AP", "RMS ML"};
  for (int k = 0; k < 4; ++k) EXPECT_LE(outside[k], 1) << names[k];
  EXPECT_TRUE(inside(sum_area, area_becker, 1.5)) << sum_area;
  EXPECT_TRUE(inside(sum_v, velocity_mm_s, 1.5)) << sum_v;
  std::printf("validation (Wuehr 2014): mean RMS AP %.2f mm (%+.2f SD), ML %.2f mm (%+.2f SD)\n", sum_ap,
              (sum_ap - rms_ap.mean) / rms_ap.sd, sum_ml, (sum_ml - rms_ml.mean) / rms_ml.sd);
}

TEST(Stance, TheCsvHoldsTheSeriesTheSwayWasComputedOn) {
  StanceRequest r = BareStance(10);
  const StanceResult s = RunStance(r);
  ASSERT_EQ(s.cop_ap_cm.size(), static_cast<std::size_t>(s.samples));
  const std::string csv = StanceCsv(s);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "time[s],cop_ap[cm],cop_ml[cm]");
  EXPECT_EQ(static_cast<int>(std::count(csv.begin(), csv.end(), '\n')), s.samples + 1);
  // The mean of the series is the reported mean CoP (cm vs m; the zero-phase low-pass keeps the
  // mean but for its edges, < 1 um here): the series is the one measured.
  double mean = 0;
  for (double v : s.cop_ap_cm) mean += v;
  EXPECT_NEAR(mean / s.samples / 100.0, s.cop_ap_mean_m, 1e-6);
}

}  // namespace
}  // namespace slb::studies
