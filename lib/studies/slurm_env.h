// What `slb simulate-study --shard auto` and `--jobs auto` read of the Slurm job they run in, from
// the variables Slurm sets in a batch job's environment (sbatch(1), "OUTPUT ENVIRONMENT VARIABLES").
//
// --shard auto: an array job `sbatch --array=1-N` runs task K with SLURM_ARRAY_TASK_ID = K,
// SLURM_ARRAY_TASK_COUNT = N, SLURM_ARRAY_TASK_MIN = 1 and SLURM_ARRAY_TASK_MAX = N; the shard is
// K/N. An array of 0..N-1 (`--array=0-2`) is shard ID+1 of N. Any other array (a subset
// `--array=2,5`, as a resubmission of missing shards is, or a step `--array=1-9:2`) does not say
// N: that is an error, and such a task is given --shard K/N explicitly.
//
// --jobs auto: SLURM_CPUS_PER_TASK (sbatch --cpus-per-task); else, inside a job,
// SLURM_JOB_CPUS_PER_NODE (the job's CPUs on this node, "4" or "4(x2),2": the first count; a
// task given no --cpus-per-task has 1, and must not start a thread per core of a shared node);
// else the CPUs this process may run on (sched_getaffinity, what nproc prints: the machine's cores
// outside any binding). Clamped to 1 .. 64, the study runner's range.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "studies/study_sweep.h"

namespace slb::studies {

/// A variable of the environment, none when unset or empty.
using Environment = std::function<std::optional<std::string>(const std::string& name)>;

/// The process's own environment (getenv).
Environment ProcessEnvironment();

/// This array task's shard (above). Throws slb::Error outside an array job (no
/// SLURM_ARRAY_TASK_ID), for a variable that is not a number (naming it), and for an array whose
/// task ids are not 1..N or 0..N-1.
Shard SlurmArrayShard(const Environment& env);

/// Worker threads for --jobs auto (above). Throws slb::Error for a Slurm variable that is not a
/// count (naming it).
int AutoJobs(const Environment& env);

}  // namespace slb::studies
