slb_add_test(NAME sim_test SOURCES body_test.cc devices_test.cc lab_test.cc DEPS slb_sim LABELS unit)
