slb_add_library(NAME slb_drivers
  SOURCES command_limiter.cc sim_gen3_driver.cc
  DEPS slb_model slb_sim)
