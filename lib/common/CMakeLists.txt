slb_add_library(NAME slb_common
  SOURCES error.cc units.cc data_file.cc
  DEPS Eigen3::Eigen tomlplusplus::tomlplusplus)
target_compile_definitions(slb_common PRIVATE
  SLB_SOURCE_DATA_DIR="${SLB_SOURCE_DATA_DIR}" SLB_SOURCE_PROTOCOLS_DIR="${SLB_SOURCE_PROTOCOLS_DIR}")
