slb_add_library(NAME slb_model
  SOURCES types.cc study.cc braking.cc force_plate.cc arm_model.cc anthropometrics.cc backpack.cc marker_set.cc body_pose.cc system_model.cc standing.cc model_files.cc
  DEPS slb_common Eigen3::Eigen)
