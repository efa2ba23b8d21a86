#include "studies/slurm_env.h"

#include <sched.h>

#include <algorithm>
#include <cstdlib>

#include "common/error.h"
#include "common/numbers.h"

namespace slb::studies {
namespace {

constexpr int kMaxJobs = 64;  // StudyRequest::jobs

std::int64_t Count(const Environment& env, const std::string& name, std::int64_t lo) {
  return ParseInteger(*env(name), name, lo, 1'000'000'000);
}

}  // namespace

Environment ProcessEnvironment() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* v = std::getenv(name.c_str());
    if (v == nullptr || *v == '\0') return std::nullopt;
    return std::string(v);
  };
}

Shard SlurmArrayShard(const Environment& env) {
  if (!env("SLURM_ARRAY_TASK_ID")) {
    throw Error(
        "--shard auto: not a task of a Slurm array job (SLURM_ARRAY_TASK_ID is not set); "
        "submit it with sbatch --array=1-N, or give --shard K/N");
  }
  if (!env("SLURM_ARRAY_TASK_COUNT"))
    throw Error("--shard auto: SLURM_ARRAY_TASK_COUNT is not set (Slurm before 18.08?); give --shard K/N");
  const std::int64_t id = Count(env, "SLURM_ARRAY_TASK_ID", 0);
  const std::int64_t n = Count(env, "SLURM_ARRAY_TASK_COUNT", 1);
  const std::int64_t lo = env("SLURM_ARRAY_TASK_MIN") ? Count(env, "SLURM_ARRAY_TASK_MIN", 0) : 1;
  const std::int64_t hi = env("SLURM_ARRAY_TASK_MAX") ? Count(env, "SLURM_ARRAY_TASK_MAX", 0) : n;
  const std::int64_t first = lo == 0 && hi == n - 1 ? 0 : 1;
  if (!((lo == 1 && hi == n) || (lo == 0 && hi == n - 1)) || id < first || id > first + n - 1) {
    throw Error("--shard auto: array task " + std::to_string(id) + " of " + std::to_string(n) + " with ids " +
                std::to_string(lo) + ".." + std::to_string(hi) +
                " is not an array of 1..N or 0..N-1 (a subset or a step says no N); give --shard K/N");
  }
  if (n > 10000)
    throw Error("--shard auto: SLURM_ARRAY_TASK_COUNT " + std::to_string(n) + ": at most 10000 shards");
  return Shard{static_cast<int>(id - first + 1), static_cast<int>(n)};
}

int AutoJobs(const Environment& env) {
  std::int64_t cpus = 0;
  if (env("SLURM_CPUS_PER_TASK")) {
    cpus = Count(env, "SLURM_CPUS_PER_TASK", 1);
  } else if (const std::optional<std::string> per_node = env("SLURM_JOB_CPUS_PER_NODE")) {
    // "4", "4(x2),2": this (the first) node's count.
    const std::size_t end = per_node->find_first_of("(,");
    cpus = ParseInteger(per_node->substr(0, end), "SLURM_JOB_CPUS_PER_NODE '" + *per_node + "'", 1,
                        1'000'000'000);
  } else {
    cpu_set_t set;
    CPU_ZERO(&set);
    cpus = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 1;
  }
  return static_cast<int>(std::clamp<std::int64_t>(cpus, 1, kMaxJobs));
}

}  // namespace slb::studies
