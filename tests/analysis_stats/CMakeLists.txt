slb_add_test(NAME analysis_stats_test
  SOURCES shapiro_wilk_test.cc friedman_test.cc wilcoxon_test.cc effect_size_test.cc rank_effect_size_test.cc holm_test.cc ellipse_test.cc
    results_text_test.cc
  DEPS slb_analysis_stats LABELS analysis)

# Runs the built `slb` binary on temporary CSV files (the `stats` and `filter` commands).
slb_add_test(NAME analysis_cli_test SOURCES cli_test.cc DEPS slb_analysis_io nlohmann_json::nlohmann_json
  LABELS analysis NEEDS slb)
