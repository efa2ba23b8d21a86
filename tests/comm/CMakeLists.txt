slb_add_test(NAME comm_test SOURCES translate_test.cc DEPS slb_comm LABELS unit)
# Real processes over LCM (needs the two executables built first).
slb_add_test(NAME comm_multiprocess_test SOURCES multiprocess_test.cc DEPS slb_common slb_comm slb_lcm_msgs nlohmann_json::nlohmann_json
             LABELS integration NEEDS slb-lab slb-controller)
# The bus options declared once (comm/bus_options.h), and the three processes refusing alike.
slb_add_test(NAME comm_bus_options_test SOURCES bus_options_test.cc DEPS slb_comm
             LABELS integration NEEDS slb-lab slb-controller slb)
# The allocation-free LCM publisher of the 1 kHz loops (counts every malloc).
slb_add_test(NAME comm_publisher_test SOURCES publisher_test.cc ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cc
             DEPS slb_comm LABELS unit)
slb_add_test(NAME comm_safe_subscribe_test SOURCES safe_subscribe_test.cc DEPS slb_comm LABELS unit)
# The bus's trust model and the plausibility of feedback (units), then issue 9's findings with the
# real processes (SERIAL: timing).
slb_add_test(NAME comm_trust_test SOURCES trust_test.cc DEPS slb_comm LABELS unit)
slb_add_test(NAME comm_safety_test SOURCES safety_test.cc DEPS slb_comm nlohmann_json::nlohmann_json
             LABELS integration SERIAL NEEDS slb-lab slb-controller)
# LCM's wire read by our own parser (comm/lcm_datagram.h, comm/bus.h) against liblcm's publisher
# and receiver, and LCM logs read by comm/lcm_log.h against what the real lcm-logger writes.
slb_add_test(NAME comm_lcm_datagram_test SOURCES lcm_datagram_test.cc DEPS slb_comm LABELS integration)
slb_add_test(NAME comm_lcm_log_test SOURCES lcm_log_test.cc DEPS slb_comm nlohmann_json::nlohmann_json LABELS integration)

# protocols/lcm/README.md against lib/comm/channels.h (reads both files; links nothing of comm).
slb_add_test(NAME comm_lcm_readme_test SOURCES lcm_readme_test.cc DEPS slb_comm LABELS unit)
# The generated Python bindings decode what the C++ types encode (python3: scripts/setup).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
slb_add_test(NAME comm_lcm_bindings_test SOURCES lcm_bindings_test.cc
  DEPS slb_store slb_lcm_msgs nlohmann_json::nlohmann_json LABELS integration NEEDS slb_lcm_gen
  DEFINES SLB_PYTHON3="${Python3_EXECUTABLE}" SLB_LCM_PYTHON_DIR="${SLB_LCM_PYTHON_DIR}")
# The lab key and the MAC on every message: key files, RFC 4231's vector, Python's hmac and the
# generated Python decoders on a signed message, the replay window, every channel on a real socket.
slb_add_test(NAME comm_message_auth_test SOURCES message_auth_test.cc ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cc
  DEPS slb_comm nlohmann_json::nlohmann_json LABELS unit NEEDS slb_lcm_gen
  DEFINES SLB_PYTHON3="${Python3_EXECUTABLE}" SLB_LCM_PYTHON_DIR="${SLB_LCM_PYTHON_DIR}")
# The MAC's cost per message, sign and verify (Google Benchmark; not a test).
slb_add_benchmark(NAME comm_message_auth_benchmark SOURCES message_auth_benchmark.cc DEPS slb_comm)
# The four-time-stamp clock offset and drift against a shifted, drifting clock in closed form.
slb_add_test(NAME comm_clock_sync_test SOURCES clock_sync_test.cc DEPS slb_comm LABELS unit)
