// slb simulate-stance: a quiet stance of one virtual participant (lib/studies/stance.h).
#include <cstdio>

#include "command.h"
#include "common/error.h"
#include "common/file_write.h"
#include "common/options.h"
#include "studies/stance.h"

namespace slb::cli {
namespace {

int Run(const std::vector<std::string>& args) {
  studies::StanceRequest r;
  bool json = false;
  std::string csv;
  Options o("slb simulate-stance", "--height H --mass M --seconds S [--backpack none|FILE] [--seed N] [--cutoff HZ] [--csv FILE] [--json]",
            "Stands one virtual participant (the dynamic body) still on the plates of the virtual lab for S s\n"
            "(after 5 s of settling) and prints where it stands and how its centre of pressure sways: the mean\n"
            "CoP from the ankles (AP forward, ML left), the mean CoM-SUP distance, the trunk's mean pitch, and\n"
            "the sway measures of `slb sway` (95 % prediction ellipse, mean velocity, mean frequency) on the\n"
            "plates' CoP low-passed at --cutoff (4th-order zero-phase Butterworth; default 10 Hz; 0: none).\n"
            "Seed N at this stature is one participant of the population (their physiology and noise).\n"
            "The default backpack (data/backpack.toml, arms held at home) is worn unless --backpack none.\n"
            "--csv writes the CoP series those measures were computed on.");
  o.Value("height", &r.height_m, "H", "height, m").Range(1.0, 2.5).Required()
      .Value("mass", &r.mass_kg, "M", "mass, kg").Range(30, 200).Required()
      .Value("seconds", &r.seconds, "S", "recorded stance, s").Range(5, 3600).Required()
      .Value("backpack", &r.backpack, "none|FILE", "no backpack, or a backpack file (default data/backpack.toml)")
      .Value("seed", &r.seed, "N", "participant (physiology and noise) seed")
      .Value("cutoff", &r.cutoff_hz, "HZ", "low-pass of the CoP before the sway measures, Hz (0: none)").Range(0, 49)
      .Value("csv", &csv, "FILE", "also write the plates' CoP (time[s],cop_ap[cm],cop_ml[cm]) to FILE")
      .Flag("json", &json, "print JSON");
  if (!o.Parse(args)) return 0;
  const studies::StanceResult s = studies::RunStance(r);
  if (!csv.empty()) {
    WriteFile(csv, studies::StanceCsv(s));
  }
  if (json) {
    std::printf("%s\n", studies::StanceJson(s).dump(2).c_str());
    return 0;
  }
  std::printf("quiet stance, %.3f m, %.1f kg (%.1f kg with what is worn), %s, %d samples at %.0f Hz\n", r.height_m,
              r.mass_kg, s.total_mass_kg, s.backpack ? "backpack" : "no backpack", s.samples, s.fs_hz);
  std::printf("mean CoP             %.1f mm ahead of the ankles, %.1f mm to the left\n", 1e3 * s.cop_ap_mean_m,
              1e3 * s.cop_ml_mean_m);
  std::printf("mean CoM-SUP         %.1f mm\n", 1e3 * s.com_sup_mean_m);
  std::printf("mean trunk pitch     %.2f deg forward\n", s.trunk_pitch_deg);
  std::printf("95%% pred. ellipse    %.3g cm^2\n", s.area_95_prediction_cm2);
  std::printf("mean velocity        %.3g cm/s\n", s.mean_velocity_cm_s);
  std::printf("mean frequency       %.3g Hz\n", s.mean_frequency_hz);
  std::printf("rms AP, ML           %.2f, %.2f mm\n", 10 * s.rms_ap_cm, 10 * s.rms_ml_cm);
  return 0;
}

const Registrar kRegistrar({"simulate-stance", "quiet stance of one virtual participant: mean CoP and its sway", Run});

}  // namespace
}  // namespace slb::cli
