slb_add_library(NAME slb_analysis_filter SOURCES butterworth.cc DEPS slb_common)
