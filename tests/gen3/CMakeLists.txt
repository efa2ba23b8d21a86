# The Kortex wire by itself (links the wire alone): golden frames, header bits, TCP framing, angles,
# the lab config, the latency histogram.
slb_add_test(NAME gen3_kortex_test
  SOURCES golden_frames_test.cc header_test.cc tcp_framing_test.cc angles_test.cc arm_config_test.cc latency_histogram_test.cc
          ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cc
  DEPS slb_kortex LABELS unit)
# The client against the virtual arm's endpoint on loopback.
slb_add_test(NAME gen3_arm_client_test SOURCES arm_client_test.cc DEPS slb_gen3 LABELS unit)
# The virtual arm's endpoint and the simulated arm's driver.
slb_add_test(NAME gen3_kortex_endpoint_test SOURCES kortex_endpoint_test.cc DEPS slb_gen3 LABELS unit)
slb_add_test(NAME gen3_sim_driver_test SOURCES sim_gen3_driver_test.cc DEPS slb_gen3 LABELS unit)
# The Kortex driver against the virtual arm's endpoint on loopback.
slb_add_test(NAME gen3_kortex_driver_test
  SOURCES kortex_gen3_driver_test.cc ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cc
  DEPS slb_gen3 LABELS unit)
# The jog's profile (no arm).
slb_add_test(NAME gen3_jog_test SOURCES gen3_jog_test.cc DEPS slb_gen3 LABELS unit)
# 10 s, two arms at 1 kHz: exclude with `ctest -LE long`.
slb_add_test(NAME gen3_kortex_rate_test SOURCES kortex_rate_test.cc DEPS slb_gen3 LABELS long SERIAL)
slb_add_benchmark(NAME bench_kortex_driver SOURCES bench_kortex_driver.cc
  DEPS slb_gen3 nlohmann_json::nlohmann_json)
# `slb gen3 probe | hold | jog` (the built binary) against a virtual arm on loopback.
slb_add_test(NAME gen3_cli_test SOURCES gen3_cli_test.cc
  DEPS slb_gen3 nlohmann_json::nlohmann_json LABELS unit NEEDS slb)
