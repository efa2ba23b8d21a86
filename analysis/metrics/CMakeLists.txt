# slb_analysis_metrics: CoM-SUP / CoP-SUP metrics from the raw streams of a study database, their
# statistics and the analyses tables.
slb_add_library(NAME slb_analysis_metrics
  SOURCES params.cc runs.cc trial_metrics.cc time_normalise.cc study.cc study_stats.cc analysis_store.cc
  DEPS slb_model slb_store slb_analysis_filter slb_analysis_stats nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads)
target_compile_definitions(slb_analysis_metrics PRIVATE SLB_VERSION="${PROJECT_VERSION}")
