// The rigid-body dynamics and the free-swing step allocate nothing: every operator new in this
// binary is counted (not only Eigen's, so std containers would be caught too).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "sim/free_swing_arm.h"
#include "sim_fixture.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace slb::sim {
namespace {

TEST(ArmDynamicsNoAlloc, StepAndEvaluationsDoNotAllocate) {
  const model::ArmModel arm = model::LoadArmModel(test::Data("robots/gen3.toml"));
  const ArmInertias in = LoadArmInertias(test::Data("robots/gen3.toml"));
  FreeSwingConfig cfg;
  cfg.damping_nms.fill(0.01);
  FreeSwingArm swing(arm, in, cfg, 1e-3);
  const model::FullJoints q = model::FullJoints::Constant(0.4), qd = model::FullJoints::Constant(0.3);
  model::FullJoints q0 = q, qd0 = model::FullJoints::Zero();
  q0[1] = 2.40;  // J2 next to its limit, moving towards it: the limit impulse runs too
  qd0[1] = 1.0;
  swing.Reset(q0, qd0);
  const ArmDynamics& d = swing.dynamics();
  const model::Pose base = model::MakePose(model::Vec3(0, 0, 1), model::Vec3(0.1, 0.2, 0.3));
  ArmMatrix m, c;
  Wrench w;
  double sink = 0.0;
  const long before = g_allocations.load();
  for (int i = 0; i < 200; ++i) swing.Step(base);
  const model::Vec3 g = swing.Gravity(base);
  d.MassMatrix(q, &m);
  d.CoriolisMatrix(q, qd, &c);
  sink += d.InverseDynamics(q, qd, qd, g, &w).sum() + d.ForwardDynamics(q, qd, qd, g).sum();
  sink += d.KineticEnergy(q, qd) + d.PotentialEnergy(q, g) + d.LinearMomentum(q, qd).sum() +
          d.AngularMomentum(q, qd).sum() + swing.Energy(base);
  const long after = g_allocations.load();
  EXPECT_GT(before, 0) << "the counter sees the loaders' allocations";
  EXPECT_EQ(after - before, 0);
  EXPECT_GT(swing.limit_hits(), 0);
  EXPECT_TRUE(std::isfinite(sink + m.sum() + c.sum()));
}

}  // namespace
}  // namespace slb::sim
