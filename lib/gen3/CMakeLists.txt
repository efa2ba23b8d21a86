# The Kinova Gen3, every end of its wire: the Kortex wire and client (kortex/, a library of its own
# on common only), the real arm's driver, the lab's arm config and bring-up, the virtual arm's
# Kortex endpoint and the simulated arm's driver.
add_subdirectory(kortex)
slb_add_library(NAME slb_gen3
  SOURCES kortex_gen3_driver.cc kortex_lab.cc gen3_bringup.cc gen3_hold.cc gen3_probe.cc gen3_jog.cc kortex_endpoint.cc
          sim_gen3_driver.cc
  DEPS slb_kortex slb_drivers slb_sim)
