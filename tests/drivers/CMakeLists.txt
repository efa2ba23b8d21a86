slb_add_test(NAME drivers_test SOURCES driver_test.cc DEPS slb_drivers slb_mpc LABELS unit)
