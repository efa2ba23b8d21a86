slb_add_test(NAME store_test
  SOURCES sqlite_test.cc schema_test.cc database_test.cc sample_io_test.cc recorder_test.cc crash_test.cc
          migration_test.cc corruption_test.cc readonly_test.cc
          digests_test.cc completeness_test.cc
  DEPS slb_store
  LABELS store
  DEFINES SLB_STORE_SCHEMA_MD="${PROJECT_SOURCE_DIR}/lib/store/SCHEMA.md"
          SLB_STORE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
slb_add_benchmark(NAME store_benchmark SOURCES recorder_benchmark.cc DEPS slb_store)

# Runs the built `slb` binary (the `participant` command) on temporary databases.
slb_add_test(NAME participant_cli_test SOURCES participant_cli_test.cc
  DEPS slb_store nlohmann_json::nlohmann_json LABELS store NEEDS slb DEFINES SLB_CLI_PATH="$<TARGET_FILE:slb>")
# Runs `slb` on copies of tests/store/data/study_v1.db: corrupt, and on read-only media.
slb_add_test(NAME store_cli_test SOURCES store_cli_test.cc DEPS slb_store LABELS store NEEDS slb
  DEFINES SLB_CLI_PATH="$<TARGET_FILE:slb>" SLB_STORE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
          SLB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
