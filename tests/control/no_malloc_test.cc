// The 1 kHz controller step allocates nothing (STYLE: EIGEN_RUNTIME_NO_MALLOC).
#define EIGEN_RUNTIME_NO_MALLOC
#include <Eigen/Core>
#include <gtest/gtest.h>

#include "control_fixture.h"

namespace slb::control {
namespace {

TEST(ControllerNoMalloc, StepAllocatesNothing) {
  const sim::LabResources res = sim::LabResources::Load(SLB_TEST_DATA_DIR);
  const ControllerConfig cfg = ControllerConfig::Load(SLB_TEST_DATA_DIR);
  sim::LabTrial trial;
  trial.condition = sim::Condition::kComp;
  test::Loop loop(res, trial, cfg);
  loop.lab.treadmill().Command(0.04);
  for (int i = 0; i < 1000; ++i) loop.Step(true);  // warm up: estimator initialised, active
  int active = 0;
  for (int i = 0; i < 2000; ++i) {
    loop.lab.Step();
    loop.in.now_us = loop.lab.now_us();
    loop.in.mocap = loop.lab.PollMocap(&loop.frame) ? &loop.frame : nullptr;
    drivers::ArmState s;
    for (int a = 0; a < 2; ++a) {
      loop.drivers[a]->Read(loop.in.now_us, &s);
      loop.in.arms[a] = ArmFeedbackIn{loop.in.now_us, s.q, s.qd};
    }
    Eigen::internal::set_is_malloc_allowed(false);
    const ControllerOutput& out = loop.controller.Step(loop.in);
    Eigen::internal::set_is_malloc_allowed(true);
    if (!(out.status.flags & kStatusHold)) ++active;
    for (int a = 0; a < 2; ++a) {
      drivers::ArmCommand c{loop.in.now_us, out.commands[a].q, out.commands[a].qd, out.commands[a].qdd};
      loop.drivers[a]->Write(loop.in.now_us, c);
    }
  }
  EXPECT_GT(active, 1900);
}

}  // namespace
}  // namespace slb::control
