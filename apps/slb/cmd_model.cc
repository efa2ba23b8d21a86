// `slb model`: the human + SL model of one participant, as the controller and the analysis see it.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "command.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/numbers.h"
#include "common/options.h"
#include "model/model_files.h"
#include "model/standing.h"

namespace slb::cli {
namespace {

int RunModel(const std::vector<std::string>& args) {
  double height = 1.74, mass = 73.7, pitch_deg = 0.0;
  int arms = 2;
  std::string posture = "home";
  std::optional<std::string> joints;
  Options o("slb model", "[--height M] [--mass KG] [--arms N] [--pitch DEG] [--posture home|zero] [--joints J1,..,J7]",
            "Masses, HCoM, CoM and arm points of a participant standing on straight legs over SUP (the\n"
            "paper's model, II-B), with the backpack's arms at their home posture or the given joints.");
  o.Value("height", &height, "M", "participant height, m").Range(0.5, 2.5)
      .Value("mass", &mass, "KG", "participant mass, kg").Range(20, 300)
      .Value("arms", &arms, "N", "arms on the backpack (0 = no backpack, HOnly)").Range(0, model::kMaxArms)
      .Value("pitch", &pitch_deg, "DEG", "trunk pitch (frontal bow), deg").Range(-90, 90)
      .Value("posture", &posture, "NAME", "arm posture: home or zero")
      .Value("joints", &joints, "LIST", "J1..J7 of every arm, deg, comma separated (overrides --posture)");
  if (!o.Parse(args)) return 0;
  if (posture != "home" && posture != "zero") throw Error("--posture: expected home or zero, got '" + posture + "'");
  const auto dir = DataDir();
  std::optional<model::BackpackModel> backpack;
  if (arms > 0) backpack = model::LoadBackpack(dir / model::kBackpackFile, arms);
  const model::SystemModel sys = model::PaperModel(
      model::LoadAnthropometricTable(dir / model::kAnthropometricsFile), height, mass, backpack);

  std::array<model::FullJoints, model::kMaxArms> q = model::HomeJoints(sys);
  if (posture == "zero") {
    for (auto& qa : q) qa.setZero();
  }
  if (joints) {
    std::vector<double> deg;
    std::stringstream ss(*joints);
    std::string item;
    while (std::getline(ss, item, ',')) deg.push_back(ParseNumber(item, "--joints", -360, 360));
    if (deg.size() != model::kArmJoints) throw Error("--joints: expected 7 comma-separated angles in deg");
    for (auto& qa : q)
      for (int j = 0; j < model::kArmJoints; ++j) qa[j] = deg[j] * M_PI / 180.0;
  }
  model::SystemData d;
  model::ComputeStanding(sys, pitch_deg * M_PI / 180, q, &d);

  std::printf("participant: %.3f m, %.1f kg; trunk %.3f m, legs %.3f m\n", height, mass, sys.human.trunk_length_m,
              sys.human.leg_length_m);
  std::printf("masses (kg): trunk %.2f, legs 2 x %.2f, backpack fixed %.2f, arms moving %.2f; system %.2f\n",
              sys.human.trunk_mass_kg, sys.human.leg_mass_kg, sys.backpack ? sys.backpack->fixed_mass_kg : 0.0,
              d.total_mass_kg - d.human_mass_kg, d.total_mass_kg);
  std::printf("trunk pitch %.1f deg, SUP (0.000, 0.000) m\n", pitch_deg);
  std::printf("HCoM  (% .4f, % .4f, % .4f) m\n", d.hcom.x(), d.hcom.y(), d.hcom.z());
  std::printf("CoM   (% .4f, % .4f, % .4f) m, CoM-SUP %.4f m\n", d.com.x(), d.com.y(), d.com.z(),
              model::Horizontal(d.com).norm());
  for (int a = 0; a < sys.num_arms(); ++a) {
    const auto& ad = d.arms[a];
    std::printf("arm %d (%s): shoulder (% .3f, % .3f, % .3f) elbow (% .3f, % .3f, % .3f) wrist (% .3f, % .3f, % .3f) "
                "CoM (% .3f, % .3f, % .3f)\n",
                a, sys.backpack->arms[a].mount_name.c_str(), ad.shoulder.x(), ad.shoulder.y(), ad.shoulder.z(),
                ad.elbow.x(), ad.elbow.y(), ad.elbow.z(), ad.wrist.x(), ad.wrist.y(), ad.wrist.z(), ad.com.x(),
                ad.com.y(), ad.com.z());
    std::printf("  dCoM_xy/dq (m/rad):");
    for (int j = 0; j < model::kActiveJoints; ++j) {
      std::printf(" J%d (% .4f, % .4f)", j + 1, d.jac_com_xy(0, 4 * a + j), d.jac_com_xy(1, 4 * a + j));
    }
    std::printf("\n");
  }
  return 0;
}

const Registrar kRegistrar({"model", "the human + SL model of a participant (masses, HCoM, CoM, arm points)", RunModel});

}  // namespace
}  // namespace slb::cli
