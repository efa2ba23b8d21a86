slb_add_library(NAME slb_analysis_stats
  SOURCES shapiro_wilk.cc friedman.cc wilcoxon.cc effect_size.cc rank_effect_size.cc holm.cc ellipse.cc descriptives.cc results_text.cc
  DEPS slb_common Boost::headers Eigen3::Eigen)
