slb_add_library(NAME slb_planning
  SOURCES planner_config.cc com_planner.cc reference_generator.cc
  DEPS slb_estimation)
# GCC 12 with -march=native (AVX-512) reports false -Wmaybe-uninitialized inside Eigen 3.4's
# packet kernels (GCC PR 105593) for the fixed-size 16x16 products here.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(slb_planning PRIVATE -Wno-maybe-uninitialized)
endif()
