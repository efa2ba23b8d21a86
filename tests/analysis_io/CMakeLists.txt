slb_add_test(NAME analysis_io_test SOURCES csv_test.cc DEPS slb_analysis_io LABELS analysis)
