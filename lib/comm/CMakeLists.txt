slb_add_library(NAME slb_comm
  SOURCES translate.cc runtime.cc
  DEPS slb_control slb_drivers slb_lcm_msgs Threads::Threads)
