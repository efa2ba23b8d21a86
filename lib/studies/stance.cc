#include "studies/stance.h"

#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include "analysis/filter/butterworth.h"
#include "analysis/io/csv.h"
#include "analysis/posturography/sway.h"
#include "common/data_file.h"
#include "common/error.h"
#include "model/backpack.h"
#include "sim/stance.h"

namespace slb::studies {
namespace {

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

}  // namespace

StanceResult RunStance(const StanceRequest& r) {
  if (!(r.height_m >= 1.0 && r.height_m <= 2.5)) throw Error("stance: height must be 1.0 to 2.5 m");
  if (!(r.mass_kg >= 30 && r.mass_kg <= 200)) throw Error("stance: mass must be 30 to 200 kg");
  if (!(r.seconds >= 5 && r.seconds <= 3600)) throw Error("stance: seconds must be 5 to 3600");
  if (!(r.cutoff_hz >= 0)) throw Error("stance: the cutoff must be >= 0 Hz");
  const std::filesystem::path data_dir = r.data_dir.empty() ? DataDir() : r.data_dir;
  sim::LabResources resources = sim::LabResources::Load(data_dir);
  sim::StanceOptions o;
  o.height_m = r.height_m;
  o.mass_kg = r.mass_kg;
  o.seconds = r.seconds;
  o.seed = r.seed;
  o.stance = r.stance;
  o.backpack = r.backpack != "none";
  if (o.backpack && !r.backpack.empty()) resources.backpack = model::LoadBackpack(r.backpack);
  const sim::StanceSignals s = sim::RunQuietStance(resources, o);
  if (s.fell) throw Error("stance: the participant fell (the CoM left the support)");
  const std::size_t n = s.cop_ap_m.size();
  StanceResult out;
  out.backpack = o.backpack;
  out.total_mass_kg = s.total_mass_kg;
  out.fs_hz = s.fs_hz;
  out.samples = static_cast<int>(n);
  out.cop_ap_mean_m = Mean(s.cop_ap_m);
  out.cop_ml_mean_m = Mean(s.cop_ml_m);
  double com_sup = 0.0;
  for (std::size_t i = 0; i < n; ++i) com_sup += std::hypot(s.com_ap_m[i] - s.sup_ap_m[i], s.com_ml_m[i] - s.sup_ml_m[i]);
  out.com_sup_mean_m = n == 0 ? 0.0 : com_sup / static_cast<double>(n);
  out.trunk_pitch_deg = Mean(s.trunk_pitch_rad) * 180.0 / M_PI;
  std::vector<double> ml_cm(n), ap_cm(n);
  for (std::size_t i = 0; i < n; ++i) {
    ml_cm[i] = 100.0 * s.cop_ml_m[i];
    ap_cm[i] = 100.0 * s.cop_ap_m[i];
  }
  if (r.cutoff_hz > 0) {
    const analysis::TransferFunction lp = analysis::ButterworthLowPass(4, r.cutoff_hz, s.fs_hz);
    ml_cm = analysis::FiltFilt(lp, ml_cm);
    ap_cm = analysis::FiltFilt(lp, ap_cm);
  }
  const analysis::SwayMetrics m = analysis::ComputeSway(ml_cm, ap_cm, s.fs_hz);
  out.area_95_prediction_cm2 = m.area_95_prediction;
  out.mean_velocity_cm_s = m.mean_velocity;
  out.mean_frequency_hz = m.mean_frequency_hz;
  out.rms_ml_cm = m.rms[0];
  out.rms_ap_cm = m.rms[1];
  out.cop_ap_cm = std::move(ap_cm);
  out.cop_ml_cm = std::move(ml_cm);
  return out;
}

nlohmann::json StanceJson(const StanceResult& r) {
  return nlohmann::json{{"cop_ap_mean_m", r.cop_ap_mean_m},
                        {"cop_ml_mean_m", r.cop_ml_mean_m},
                        {"com_sup_mean_m", r.com_sup_mean_m},
                        {"trunk_pitch_deg", r.trunk_pitch_deg},
                        {"area_95_prediction_cm2", r.area_95_prediction_cm2},
                        {"mean_velocity_cm_s", r.mean_velocity_cm_s},
                        {"mean_frequency_hz", r.mean_frequency_hz}};
}

std::string StanceCsv(const StanceResult& r) {
  std::vector<double> time_s(r.cop_ap_cm.size());
  for (std::size_t i = 0; i < time_s.size(); ++i) time_s[i] = static_cast<double>(i) / r.fs_hz;
  analysis::DelimitedWriter w({"time[s]", "cop_ap[cm]", "cop_ml[cm]"});
  w.AddNumeric(std::move(time_s));
  w.AddNumeric(r.cop_ap_cm);
  w.AddNumeric(r.cop_ml_cm);
  return w.ToString();
}

}  // namespace slb::studies
