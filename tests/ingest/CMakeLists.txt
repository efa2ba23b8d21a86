# slb import lcm: logs written here with lcm::LogFile (good, hostile, cut short), and a log written
# by the real lcm-logger while the lab's processes run a short session (against the live recording).
# The CLI test is SERIAL: sharing the two cores with the rest of the suite, its import found 2 of
# the session's 3 trials in 5 full-suite runs on the development machine (2026-12-24), and 3 of 3 in
# 7 of 7 runs alone or two at a time. Likely cause, not confirmed: lcm-logger, a third process
# reading the lab's 1 kHz traffic, lost the one trial_start of a trial (the importer cannot open a
# trial whose start it never saw).
slb_add_test(NAME lcm_import_test SOURCES lcm_import_test.cc DEPS slb_ingest LABELS ingest)
slb_add_test(NAME lcm_import_cli_test SOURCES lcm_import_cli_test.cc
  DEPS slb_store slb_comm slb_analysis_io nlohmann_json::nlohmann_json LABELS ingest SERIAL NEEDS slb slb-lab slb-controller)

# slb import c3d, report and export c3d on a real C3D file with force plates (tests/data/c3d, BSD).
slb_add_test(NAME c3d_import_cli_test SOURCES c3d_import_cli_test.cc
  DEPS slb_store slb_c3d slb_analysis_filter LABELS ingest NEEDS slb
  DEFINES SLB_C3D_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data/c3d")
slb_add_benchmark(NAME c3d_import_benchmark SOURCES c3d_import_benchmark.cc DEPS slb_ingest)
if(TARGET c3d_import_benchmark)  # only when SLB_BUILD_BENCHMARKS
  target_compile_definitions(c3d_import_benchmark PRIVATE SLB_C3D_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data/c3d")
endif()
