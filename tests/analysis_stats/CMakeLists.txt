slb_add_test(NAME analysis_stats_test
  SOURCES shapiro_wilk_test.cc friedman_test.cc wilcoxon_test.cc effect_size_test.cc holm_test.cc ellipse_test.cc
  DEPS slb_analysis_stats LABELS analysis)
