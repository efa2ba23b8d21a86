// scripts/slurm-sweep on a real Slurm: a one-node cluster started on this machine
// (slurm_cluster.h) runs a sweep of 2 participants x 3 draws as a 3-task array and a merge job,
// whose result must equal the unsharded `slb simulate-study` run exactly; then one task of a second
// sweep is cancelled while it runs, and `--resume` must rerun that shard only, the result still
// exact. Also the per-draw cost and the wall times, printed for README "On a cluster". Without the
// cluster: `--shard auto` outside an array job, and slurm-sweep's refusals.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "studies/study_sweep.h"
#include "tests/studies/slurm_cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::testing {
namespace {

namespace fs = std::filesystem;

const std::string kSlb = std::string(SLB_BINARY_DIR) + "/apps/slb/slb";
const std::string kSweepScript = std::string(SLB_SOURCE_DIR) + "/scripts/slurm-sweep";
// The sweep: 2 participants of the paper's protocol, 3 draws of two unvalidated parameters.
const std::string kSweep =
    "--participants 2 --seed 7 --draws 3 "
    "--vary human.neural.delay=0.14:0.18,lab.population.reach_fraction.mean=0.8:0.9";

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// "slurm-sweep: array job 12: ..." -> "12".
std::string JobId(const std::string& out, const std::string& kind) {
  std::smatch m;
  return std::regex_search(out, m, std::regex(kind + " job ([0-9]+)")) ? m[1].str() : "";
}

// The queue's lines "ARRAY_JOB_ID JOB_ID STATE".
std::string Queue() { return RunCommand("squeue -h --me -o '%F %i %T'").out; }

bool InQueue(const std::string& job) {
  const std::string q = "\n" + Queue();
  return q.find("\n" + job + " ") != std::string::npos;
}

// Everything a failure should show: the queue, the sweep's logs, the daemons'.
std::string Diagnostics(const SlurmCluster& cluster, const fs::path& sweep_dir) {
  std::string s = "---- squeue\n" + Queue();
  if (fs::exists(sweep_dir / "logs")) {
    for (const auto& e : fs::directory_iterator(sweep_dir / "logs")) {
      s += "---- " + e.path().string() + "\n" + testutil::ReadBytes(e.path());
    }
  }
  return s + cluster.Logs();
}

struct Cost {
  std::vector<double> wall_s, cpu_s, peak_mb;
};

// The "draw D done: W s wall, C s CPU, peak RSS M MiB" lines of `text`.
void AddCosts(const std::string& text, Cost* cost) {
  const std::regex line("draw [0-9]+ done: ([0-9.]+) s wall, ([0-9.]+) s CPU, peak RSS ([0-9.]+) MiB");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), line); it != std::sregex_iterator(); ++it) {
    cost->wall_s.push_back(std::stod((*it)[1].str()));
    cost->cpu_s.push_back(std::stod((*it)[2].str()));
    cost->peak_mb.push_back(std::stod((*it)[3].str()));
  }
}

std::string MinMedianMax(std::vector<double> v) {
  if (v.empty()) return "none";
  std::sort(v.begin(), v.end());
  char s[96];
  std::snprintf(s, sizeof s, "%.2f / %.2f / %.2f", v.front(), v[v.size() / 2], v.back());
  return s;
}

// What must be equal between a merged result and the unsharded run: the file as written, but for
// the shards' names ("1/3", ... against "1/1"). It must also read back as a sweep result.
nlohmann::json Comparable(const fs::path& file) {
  studies::ReadSweepFile(file);
  nlohmann::json j = nlohmann::json::parse(testutil::ReadBytes(file));
  j.erase("shards");
  return j;
}

TEST(SlurmSweep, AnArrayMergesExactlyAndResumeRerunsOnlyTheCancelledShard) {
  testutil::TempDir tmp;
  const fs::path root = tmp.File("");
  SlurmCluster cluster(root / "cluster");
  const std::string why = cluster.Start();
  ASSERT_EQ(why, "") << "could not start the one-node Slurm cluster";

  // The unsharded run, as one process on both cores.
  const auto t_ref = std::chrono::steady_clock::now();
  const CommandResult ref = RunCommand(kSlb + " simulate-study " + kSweep + " --jobs 2 --db " +
                                       (root / "ref").string() + " --out " + (root / "ref.json").string());
  const double ref_wall = Seconds(t_ref);
  ASSERT_EQ(ref.exit_code, 0) << ref.out;
  Cost ref_cost;
  AddCosts(ref.out, &ref_cost);
  const nlohmann::json want = Comparable(root / "ref.json");
  ASSERT_EQ(want.at("draws").size(), 3u);

  // Sweep 1: a 3-task array and its merge; slurm-sweep returns before they ran.
  const fs::path a = root / "a";
  const auto t_array = std::chrono::steady_clock::now();
  const CommandResult submitted = RunCommand(kSweepScript + " --shards 3 " + kSweep + " --db " + a.string() +
                                             " --out " + (root / "a.json").string());
  ASSERT_EQ(submitted.exit_code, 0) << submitted.out << Diagnostics(cluster, a);
  const std::string array = JobId(submitted.out, "array"), merge = JobId(submitted.out, "merge");
  ASSERT_FALSE(array.empty()) << submitted.out;
  ASSERT_FALSE(merge.empty()) << submitted.out;
  EXPECT_FALSE(fs::exists(root / "a.json")) << "slurm-sweep waited for the jobs";
  ASSERT_TRUE(SlurmCluster::WaitFor([&] { return fs::exists(root / "a.json") && !InQueue(merge); }, 400))
      << "the merge did not write a.json\n"
      << Diagnostics(cluster, a);
  const double array_wall = Seconds(t_array);
  EXPECT_EQ(Comparable(root / "a.json"), want) << "the merged array's result differs from the unsharded run";
  const nlohmann::json merged = nlohmann::json::parse(testutil::ReadBytes(root / "a.json"));
  EXPECT_EQ(merged.at("shards"), nlohmann::json({"1/3", "2/3", "3/3"}));
  // Task K ran shard K/N (the array's --shard auto): draw K - 1, and logged its cost.
  Cost cost;
  for (int k = 1; k <= 3; ++k) {
    const std::string log =
        testutil::ReadBytes(a / "logs" / ("shard_" + std::to_string(k) + "-" + array + ".log"));
    EXPECT_NE(log.find("shard " + std::to_string(k) + "/3 of 3 draws"), std::string::npos) << log;
    EXPECT_NE(log.find("draw " + std::to_string(k - 1) + " done"), std::string::npos) << log;
    AddCosts(log, &cost);
  }
  ASSERT_EQ(cost.cpu_s.size(), 3u);
  EXPECT_TRUE(fs::exists(a / "logs" / ("merge-" + merge + ".log")));
  EXPECT_FALSE(fs::exists(a / "draw_0000.db")) << "the draws' databases go without --keep-dbs";
  std::printf(
      "per draw (2 participants, one draw per array task, 1 CPU each), min / median / max over %zu draws:\n"
      "  CPU %s s, peak RSS %s MiB, wall %s s\n",
      cost.cpu_s.size(), MinMedianMax(cost.cpu_s).c_str(), MinMedianMax(cost.peak_mb).c_str(),
      MinMedianMax(cost.wall_s).c_str());
  std::printf(
      "unsharded (--jobs 2): %.1f s wall, per draw CPU %s s; 3-task array + merge, submission to result: "
      "%.1f s wall\n",
      ref_wall, MinMedianMax(ref_cost.cpu_s).c_str(), array_wall);

  // Sweep 2: task 2 is cancelled while it runs; the others finish, the merge never runs.
  const fs::path b = root / "b";
  const CommandResult second = RunCommand(kSweepScript + " --shards 3 " + kSweep + " --db " + b.string() +
                                          " --out " + (root / "b.json").string());
  ASSERT_EQ(second.exit_code, 0) << second.out;
  const std::string array2 = JobId(second.out, "array"), merge2 = JobId(second.out, "merge");
  ASSERT_TRUE(SlurmCluster::WaitFor(
      [&] {
        return RunCommand("squeue -h -j " + array2 + "_2 -o %T").out.find("RUNNING") != std::string::npos;
      },
      300))
      << "task 2 never ran\n"
      << Diagnostics(cluster, b);
  ASSERT_EQ(RunCommand("scancel " + array2 + "_2").exit_code, 0);
  ASSERT_TRUE(SlurmCluster::WaitFor([&] { return !InQueue(array2) && !InQueue(merge2); }, 400))
      << "the array or its merge stayed in the queue\n"
      << Diagnostics(cluster, b);
  ASSERT_TRUE(fs::exists(b / "shards/shard_1.json")) << Diagnostics(cluster, b);
  ASSERT_TRUE(fs::exists(b / "shards/shard_3.json")) << Diagnostics(cluster, b);
  ASSERT_FALSE(fs::exists(b / "shards/shard_2.json")) << "task 2 finished before it was cancelled";
  EXPECT_FALSE(fs::exists(root / "b.json")) << "the merge ran without shard 2";
  const std::string shard1 = testutil::ReadBytes(b / "shards/shard_1.json");
  const std::string shard3 = testutil::ReadBytes(b / "shards/shard_3.json");
  const auto mtime1 = fs::last_write_time(b / "shards/shard_1.json");
  const auto mtime3 = fs::last_write_time(b / "shards/shard_3.json");

  const CommandResult resumed = RunCommand(kSweepScript + " --resume " + b.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << Diagnostics(cluster, b);
  EXPECT_NE(resumed.out.find("2 of 3 shards done; resubmitting 2"), std::string::npos) << resumed.out;
  const std::string array3 = JobId(resumed.out, "array"), merge3 = JobId(resumed.out, "merge");
  ASSERT_FALSE(array3.empty()) << resumed.out;
  ASSERT_TRUE(SlurmCluster::WaitFor([&] { return fs::exists(root / "b.json") && !InQueue(merge3); }, 400))
      << "the resumed sweep did not write b.json\n"
      << Diagnostics(cluster, b);
  EXPECT_EQ(Comparable(root / "b.json"), want) << "the resumed sweep's result differs from the unsharded run";
  // Only shard 2 ran again: one new task log, the other shards' files untouched.
  for (int k = 1; k <= 3; ++k) {
    EXPECT_EQ(fs::exists(b / "logs" / ("shard_" + std::to_string(k) + "-" + array3 + ".log")), k == 2) << k;
  }
  EXPECT_EQ(testutil::ReadBytes(b / "shards/shard_1.json"), shard1);
  EXPECT_EQ(testutil::ReadBytes(b / "shards/shard_3.json"), shard3);
  EXPECT_EQ(fs::last_write_time(b / "shards/shard_1.json"), mtime1);
  EXPECT_EQ(fs::last_write_time(b / "shards/shard_3.json"), mtime3);
  // A third --resume finds nothing to do.
  const CommandResult again = RunCommand(kSweepScript + " --resume " + b.string());
  EXPECT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find("nothing to resubmit"), std::string::npos) << again.out;
}

TEST(SlurmSweep, ShardAutoOutsideAnArrayJobIsAClearError) {
  testutil::TempDir tmp;
  const CommandResult r = RunCommand("env -u SLURM_ARRAY_TASK_ID " + kSlb + " simulate-study " + kSweep +
                                     " --shard auto --db " + tmp.File("d") + " --out " + tmp.File("o.json"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--shard auto: not a task of a Slurm array job (SLURM_ARRAY_TASK_ID is not set)"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(tmp.File("o.json")));
  // Inside a resubmitted subset, auto cannot know N.
  const CommandResult subset = RunCommand(
      "SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=1 SLURM_ARRAY_TASK_MIN=2 SLURM_ARRAY_TASK_MAX=2 " + kSlb +
      " simulate-study " + kSweep + " --shard auto --db " + tmp.File("d") + " --out " + tmp.File("o.json"));
  EXPECT_EQ(subset.exit_code, 2) << subset.out;
  EXPECT_NE(subset.out.find("give --shard K/N"), std::string::npos) << subset.out;
}

TEST(SlurmSweep, SlurmSweepRefusesWhatItCannotSubmit) {
  testutil::TempDir tmp;
  const auto refused = [&](const std::string& args, const std::string& message) {
    const CommandResult r = RunCommand(kSweepScript + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << args << "\n" << r.out;
  };
  const std::string db = " --db " + tmp.File("s") + " --out " + tmp.File("o.json");
  refused(kSweep + db, "--shards N is required");
  refused("--shards 4 " + kSweep + db, "--shards 4 exceeds --draws 3");
  refused("--shards x " + kSweep + db, "--shards 'x': expected a positive integer");
  refused("--shards 3 --participants 2 --draws 3" + db, "--vary P=LO:HI[,...] is required");
  refused("--shards 3 --shard 1/3 " + kSweep + db, "--shard: each array task takes its own");
  refused("--shards 3 --sbatch '--array=1-9' " + kSweep + db,
          "--sbatch: --array=1-9 is set by slurm-sweep itself");
  refused("--resume " + tmp.File("nowhere"), "no such directory");
  refused("--resume " + tmp.File(""), "not a sweep of scripts/slurm-sweep");
  EXPECT_FALSE(fs::exists(tmp.File("s"))) << "a refused sweep made its directory";
}

}  // namespace
}  // namespace slb::testing
