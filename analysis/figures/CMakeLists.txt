# slb_analysis_figures: the paper's figures as data and their rendering through gnuplot-iostream.
slb_add_library(NAME slb_analysis_figures
  SOURCES figure.cc study_figures.cc
  DEPS slb_analysis_metrics Boost::iostreams Boost::filesystem Boost::system Threads::Threads)
