slb_add_test(NAME protocol_test
  SOURCES protocol_test.cc session_runner_test.cc kill_test.cc
  DEPS slb_protocol
  LABELS protocol)

# Runs the built `slb` binary (session status, bad input) on temporary databases.
if(TARGET slb)
  slb_add_test(NAME session_cli_test SOURCES session_cli_test.cc
    DEPS slb_protocol nlohmann_json::nlohmann_json LABELS protocol)
  if(TARGET session_cli_test)
    add_dependencies(session_cli_test slb)
  endif()
endif()
