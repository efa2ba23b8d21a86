# slb_studies: studies in silico and the benches: the virtual study (study_runner, with the
# parallel workers' marker mirror and its progress bar), the sweep over the unvalidated parameters
# (study_sweep, with the Slurm array task's shard and CPUs: slurm_env), the quiet stance (stance), the controller's benches (controller_bench,
# kortex_bench with kortex_lockstep) and the QP dump (qp_dump).
slb_add_library(NAME slb_studies
  SOURCES study_runner.cc study_sweep.cc slurm_env.cc marker_mirror.cc progress_bar.cc stance.cc controller_bench.cc kortex_bench.cc
          kortex_lockstep.cc qp_dump.cc
  DEPS slb_protocol slb_lab slb_gen3 slb_analysis_posturography slb_analysis_filter slb_analysis_metrics nlohmann_json::nlohmann_json
       Threads::Threads)
