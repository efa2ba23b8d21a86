// What `--shard auto` and `--jobs auto` read of a Slurm job (lib/studies/slurm_env.h), against the
// variables sbatch(1) documents for an array task, on environments made up for each case.
#include <gtest/gtest.h>

#include <sched.h>

#include <map>
#include <string>

#include "common/error.h"
#include "studies/slurm_env.h"
#include "tests/support/test_files.h"

namespace slb::studies {
namespace {

Environment Env(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const std::string& name) -> std::optional<std::string> {
    const auto it = vars.find(name);
    if (it == vars.end()) return std::nullopt;
    return it->second;
  };
}

TEST(SlurmEnv, AnArrayOfOneToNIsShardIdOfN) {
  const Shard s = SlurmArrayShard(Env({{"SLURM_ARRAY_TASK_ID", "3"},
                                       {"SLURM_ARRAY_TASK_COUNT", "4"},
                                       {"SLURM_ARRAY_TASK_MIN", "1"},
                                       {"SLURM_ARRAY_TASK_MAX", "4"}}));
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 4);
  // Without MIN and MAX (they came later than COUNT): 1..N.
  const Shard t = SlurmArrayShard(Env({{"SLURM_ARRAY_TASK_ID", "1"}, {"SLURM_ARRAY_TASK_COUNT", "1"}}));
  EXPECT_EQ(t.index, 1);
  EXPECT_EQ(t.count, 1);
}

TEST(SlurmEnv, AnArrayOfZeroToNMinusOneIsShardIdPlusOne) {
  const Shard s = SlurmArrayShard(Env({{"SLURM_ARRAY_TASK_ID", "0"},
                                       {"SLURM_ARRAY_TASK_COUNT", "3"},
                                       {"SLURM_ARRAY_TASK_MIN", "0"},
                                       {"SLURM_ARRAY_TASK_MAX", "2"}}));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
}

TEST(SlurmEnv, OutsideAnArrayOrInASubsetOrAStepAutoIsAnError) {
  EXPECT_NE(testutil::ErrorOf([] { SlurmArrayShard(Env({})); }).find("SLURM_ARRAY_TASK_ID is not set"),
            std::string::npos);
  // A resubmitted subset (--array=2,5): COUNT 2 with ids 2..5.
  EXPECT_NE(testutil::ErrorOf([] {
              SlurmArrayShard(Env({{"SLURM_ARRAY_TASK_ID", "5"},
                                   {"SLURM_ARRAY_TASK_COUNT", "2"},
                                   {"SLURM_ARRAY_TASK_MIN", "2"},
                                   {"SLURM_ARRAY_TASK_MAX", "5"}}));
            }).find("give --shard K/N"),
            std::string::npos);
  // A step (--array=1-9:2): COUNT 5 with ids 1..9.
  EXPECT_THROW(SlurmArrayShard(Env({{"SLURM_ARRAY_TASK_ID", "3"},
                                    {"SLURM_ARRAY_TASK_COUNT", "5"},
                                    {"SLURM_ARRAY_TASK_MIN", "1"},
                                    {"SLURM_ARRAY_TASK_MAX", "9"}})),
               Error);
  EXPECT_NE(testutil::ErrorOf([] {
              SlurmArrayShard(Env({{"SLURM_ARRAY_TASK_ID", "x"}, {"SLURM_ARRAY_TASK_COUNT", "2"}}));
            }).find("SLURM_ARRAY_TASK_ID"),
            std::string::npos);
}

TEST(SlurmEnv, JobsAutoIsTheTasksCpusThenTheJobsThenTheProcesss) {
  EXPECT_EQ(AutoJobs(Env({{"SLURM_CPUS_PER_TASK", "6"}, {"SLURM_JOB_CPUS_PER_NODE", "12"}})), 6);
  EXPECT_EQ(AutoJobs(Env({{"SLURM_JOB_CPUS_PER_NODE", "4(x2),2"}})), 4);
  EXPECT_EQ(AutoJobs(Env({{"SLURM_JOB_CPUS_PER_NODE", "1"}})), 1);
  EXPECT_EQ(AutoJobs(Env({{"SLURM_CPUS_PER_TASK", "256"}})), 64);  // the runner's most
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(AutoJobs(Env({})), std::min(64, CPU_COUNT(&set)));
  EXPECT_NE(testutil::ErrorOf([] {
              AutoJobs(Env({{"SLURM_CPUS_PER_TASK", "two"}}));
            }).find("SLURM_CPUS_PER_TASK"),
            std::string::npos);
}

}  // namespace
}  // namespace slb::studies
