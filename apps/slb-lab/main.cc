// slb-lab: the virtual lab as a process, in real time over LCM (channels: lib/comm/channels.h).
// Publishes motion capture, force plates, treadmill, button and arm status; takes treadmill and arm
// commands. The arms are behind the simulated Gen3 drivers, so a stale or missing command holds them.
#include <lcm/lcm-cpp.hpp>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

#include "comm/channels.h"
#include "comm/runtime.h"
#include "comm/translate.h"
#include "common/data_file.h"
#include "common/error.h"
#include "drivers/sim_gen3_driver.h"
#include "sim/lab.h"
#include "slb_lcm/button_t.hpp"
#include "slb_lcm/treadmill_t.hpp"

namespace po = boost::program_options;
using namespace slb;

namespace {

struct Handler {
  int num_arms{0};
  std::vector<drivers::ArmCommand> commands;
  std::vector<bool> have_command;
  double belt_command{0};
  long arm_commands{0}, rejected{0};
  void OnArm(const lcm::ReceiveBuffer*, const std::string&, const slb_lcm::arm_command_t* m) {
    drivers::ArmCommand c;
    bool hold = false;
    if (!comm::FromMessage(*m, num_arms, &c, &hold)) {
      ++rejected;
      return;
    }
    ++arm_commands;
    if (hold) c.utime_us = 0;  // an explicit hold: let the limiter brake to rest
    commands[m->arm] = c;
    have_command[m->arm] = true;
  }
  void OnTreadmill(const lcm::ReceiveBuffer*, const std::string&, const slb_lcm::treadmill_t* m) {
    belt_command = std::abs(m->belt_speed);  // backward speed; sign convention: negative = backward
  }
};

int Run(int argc, char** argv) {
  std::string url = comm::kDefaultLcmUrl, task_name = "frontal_bow", condition_name = "Comp";
  double duration = 10, height = 1.74, mass = 73.7, start_belt = -1;
  std::uint64_t seed = 1;
  po::options_description opts("slb-lab [options]: the virtual lab in real time over LCM");
  opts.add_options()("help,h", "this help")
      ("lcm-url", po::value(&url)->default_value(url), "LCM provider URL")
      ("duration", po::value(&duration)->default_value(10), "seconds to run (0 = until SIGINT/SIGTERM)")
      ("task", po::value(&task_name)->default_value(task_name), "frontal_bow or lateral_bow")
      ("condition", po::value(&condition_name)->default_value(condition_name), "HOnly, NoComp or Comp")
      ("height", po::value(&height)->default_value(1.74), "participant height, m")
      ("mass", po::value(&mass)->default_value(73.7), "participant mass, kg")
      ("seed", po::value(&seed)->default_value(1), "participant and device noise seed")
      ("start-belt", po::value(&start_belt), "start the belt at this backward speed (m/s) without a command")
      ("summary-json", "print a JSON summary at exit");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw Error(e.what());
  }
  if (vm.count("help")) {
    std::cout << opts;
    return 0;
  }
  const auto task = sim::ParseTask(task_name);
  const auto condition = sim::ParseCondition(condition_name);
  if (!task) throw Error("--task: expected frontal_bow or lateral_bow, got '" + task_name + "'");
  if (!condition) throw Error("--condition: expected HOnly, NoComp or Comp, got '" + condition_name + "'");

  const sim::LabResources res = sim::LabResources::Load(DataDir());
  sim::Rng rng(seed);
  sim::LabTrial trial;
  trial.task = *task;
  trial.condition = *condition;
  trial.participant = sim::DrawParticipant(res.config.population, &rng);
  trial.participant.height_m = height;
  trial.participant.mass_kg = mass;
  trial.behaviour = sim::DrawTrial(trial.participant, res.config.population, &rng);
  trial.seed = rng.Next();
  sim::VirtualLab lab(res, trial);
  std::vector<std::unique_ptr<drivers::SimGen3Driver>> arms;
  for (int a = 0; a < lab.num_arms(); ++a) {
    arms.push_back(std::make_unique<drivers::SimGen3Driver>(&lab.arm(a), res.backpack.arms[a], drivers::LimiterConfig{}));
    arms.back()->Configure();
    arms.back()->Activate();
  }

  lcm::LCM lcm(url);
  if (!lcm.good()) throw Error("--lcm-url: cannot open LCM at '" + url + "'");
  Handler h;
  h.num_arms = lab.num_arms();
  h.commands.resize(lab.num_arms());
  h.have_command.assign(lab.num_arms(), false);
  lcm.subscribe(comm::kArmCommandChannel, &Handler::OnArm, &h);
  lcm.subscribe(comm::kTreadmillCommandChannel, &Handler::OnTreadmill, &h);
  if (start_belt >= 0) h.belt_command = start_belt;

  comm::InstallStopHandlers();
  const std::string rt = comm::TryRealtime(70);
  if (!rt.empty()) std::fprintf(stderr, "slb-lab: warning: %s\n", rt.c_str());

  model::SystemModel paper_model{model::ComputeHumanSegments(res.anthropometrics, height, mass), std::nullopt,
                                 model::HumanComMode::kTrunkAndLegs};
  if (*condition != sim::Condition::kHOnly) paper_model.backpack = res.backpack;
  const std::int64_t wall0 = comm::WallClockUs();
  comm::DeadlineLoop loop(std::chrono::microseconds(1000));
  model::MarkerFrame frame(res.markers.size());
  sim::PlateSample plates;
  long mocap = 0, plate_msgs = 0, status_msgs = 0, n = 0;
  double com_sup_model = 0, com_sup_phys = 0;
  std::int32_t frame_id = 0;
  std::string stop = "none";
  double stop_s = 0;
  while (!comm::StopRequested() && (duration <= 0 || lab.now_us() < duration * 1e6)) {
    while (lcm.handleTimeout(0) > 0) {
    }
    lab.treadmill().Command(h.belt_command);
    lab.Step();
    const std::int64_t now = wall0 + lab.now_us();
    drivers::ArmState s;
    for (int a = 0; a < lab.num_arms(); ++a) {
      if (h.have_command[a]) arms[a]->Write(now, h.commands[a]);
      arms[a]->Read(now, &s);
      const slb_lcm::arm_status_t m = comm::ToMessage(a, frame_id, s, 2);
      lcm.publish(comm::kArmStatusChannel, &m);
      ++status_msgs;
    }
    ++frame_id;
    if (lab.PollMocap(&frame)) {
      frame.utime_us += wall0;
      const slb_lcm::mocap_frame_t m = comm::ToMessage(frame, res.markers);
      lcm.publish(comm::kMocapChannel, &m);
      ++mocap;
    }
    if (lab.PollPlates(&plates)) {
      for (int p = 0; p < sim::kNumPlates; ++p) {
        const slb_lcm::force_plate_t m = comm::ToMessage(now, p, plates.plates[p]);
        lcm.publish(comm::kForcePlateChannel, &m);
        ++plate_msgs;
      }
      slb_lcm::treadmill_t t{now, -lab.MeasuredBeltSpeed(), -lab.treadmill().displacement_m()};
      lcm.publish(comm::kTreadmillStatusChannel, &t);
      slb_lcm::button_t b{now, lab.button_pressed(), lab.body().foot_lifted};
      lcm.publish(comm::kButtonChannel, &b);
    }
    const sim::BodyState& body = lab.body();
    if (stop == "none") {
      if (body.foot_lifted) stop = "foot_lift";
      if (body.button_released) stop = "button_release";
      if (stop != "none") stop_s = lab.now_us() * 1e-6;
    }
    if (stop == "none" && h.belt_command > 0) {
      std::array<model::FullJoints, model::kMaxArms> q{};
      for (int a = 0; a < lab.num_arms(); ++a) q[a] = lab.arm(a).true_q();
      model::SystemData d;
      model::ComputeSystem(paper_model, body.hip_left, body.hip_right, body.trunk, q, &d);
      const model::Vec2 sup = model::Horizontal(body.trunk.translation());
      com_sup_model += (model::Horizontal(d.com) - sup).norm();
      com_sup_phys += (model::Horizontal(body.com) - sup).norm();
      ++n;
    }
    // The simulated world runs on the wall clock: after a late tick the missed milliseconds are
    // simulated back to back, so the time stamps the controller sees never fall behind.
    loop.WaitCatchUp();
  }
  for (auto& a : arms) a->Deactivate();
  if (vm.count("summary-json")) {
    const double secs = lab.now_us() * 1e-6;
    nlohmann::json j{{"seconds", secs},
                     {"mocap_frames", mocap},
                     {"plate_messages", plate_msgs},
                     {"arm_status_messages", status_msgs},
                     {"arm_commands_received", h.arm_commands},
                     {"arm_commands_rejected", h.rejected},
                     {"overruns", loop.overruns()},
                     {"stop", stop},
                     {"stop_s", stop_s},
                     {"mean_com_sup_model_m", n ? com_sup_model / n : 0.0},
                     {"mean_com_sup_physics_m", n ? com_sup_phys / n : 0.0},
                     {"realtime", rt.empty()}};
    std::cout << j.dump() << std::endl;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const slb::Error& e) {
    std::fprintf(stderr, "slb-lab: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slb-lab: error: %s\n", e.what());
    return 1;
  }
}
