slb_add_test(NAME analysis_report_test
  SOURCES report_test.cc figures_test.cc
  DEPS slb_report slb_test_synthetic_study LABELS analysis
  DEFINES SLB_REPORT_GOLDEN="${CMAKE_CURRENT_SOURCE_DIR}/data/small_study_stats.json")

# Runs the built `slb` binary (report, reanalyze, export) on synthetic databases.
slb_add_test(NAME report_cli_test SOURCES report_cli_test.cc
  DEPS slb_report slb_test_synthetic_study LABELS analysis NEEDS slb DEFINES SLB_CLI_PATH="$<TARGET_FILE:slb>")

slb_add_benchmark(NAME report_benchmark SOURCES report_benchmark.cc DEPS slb_report slb_test_synthetic_study)

# index.html in headless Chromium (Debian's chromium, scripts/setup): screenshot, no overflow at 600 px.
slb_add_test(NAME report_browser_test SOURCES report_browser_test.cc
  DEPS slb_report slb_test_synthetic_study LABELS analysis)
