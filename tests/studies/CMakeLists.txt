# The sweep of virtual studies (draws, overlay data directories, shards merged exactly, result
# files written atomically, the Slurm array task's shard and CPUs) and the quiet-stance summary of
# `slb simulate-stance`.
slb_add_test(NAME studies_sweep_test SOURCES study_sweep_test.cc slurm_env_test.cc DEPS slb_studies LABELS studies
  DEFINES SLB_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# `slb bench controller` (the built binary): its JSON, its text and its bad options.
slb_add_test(NAME studies_bench_cli_test SOURCES bench_cli_test.cc DEPS slb_common nlohmann_json::nlohmann_json
  LABELS studies NEEDS slb)
# The lab step with its arms served over Kortex and driven by KortexArms (KortexLockstep),
# lock-stepped against the same trial with the simulated drivers.
slb_add_test(NAME studies_kortex_lab_step_test SOURCES kortex_lab_step_test.cc DEPS slb_studies LABELS unit)
# scripts/slurm-sweep on a one-node Slurm cluster the test starts (munged, slurmctld, slurmd; as
# root): a 3-task array merged exactly, a cancelled task resumed; slurm-sweep's refusals.
slb_add_test(NAME studies_slurm_sweep_test SOURCES slurm_sweep_test.cc DEPS slb_studies LABELS studies slurm
  NEEDS slb DEFINES SLB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
