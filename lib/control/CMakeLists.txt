slb_add_library(NAME slb_control
  SOURCES balance_controller.cc
  DEPS slb_model slb_estimation slb_planning slb_mpc)
