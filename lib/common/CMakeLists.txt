slb_add_library(NAME slb_common
  SOURCES error.cc units.cc data_file.cc clock.cc realtime.cc numbers.cc options.cc text.cc sample_step.cc file_write.cc config_fields.cc
  DEPS Eigen3::Eigen tomlplusplus::tomlplusplus Boost::program_options Threads::Threads)
target_compile_definitions(slb_common PRIVATE
  SLB_SOURCE_DATA_DIR="${SLB_SOURCE_DATA_DIR}" SLB_SOURCE_PROTOCOLS_DIR="${SLB_SOURCE_PROTOCOLS_DIR}"
  SLB_VERSION="${PROJECT_VERSION}")
