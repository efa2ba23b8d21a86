slb_add_library(NAME slb_estimation
  SOURCES estimator_config.cc state_estimator.cc
  DEPS slb_common Eigen3::Eigen)
