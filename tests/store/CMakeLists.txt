slb_add_test(NAME store_test
  SOURCES sqlite_test.cc schema_test.cc database_test.cc sample_io_test.cc recorder_test.cc crash_test.cc
  DEPS slb_store
  LABELS store)
if(TARGET store_test)
  target_compile_definitions(store_test PRIVATE SLB_STORE_SCHEMA_MD="${PROJECT_SOURCE_DIR}/lib/store/SCHEMA.md")
endif()
slb_add_benchmark(NAME store_benchmark SOURCES recorder_benchmark.cc DEPS slb_store)
