slb_add_test(NAME common_test SOURCES data_file_test.cc units_test.cc text_test.cc clock_test.cc options_test.cc sample_step_test.cc file_write_test.cc DEPS slb_common LABELS unit)
