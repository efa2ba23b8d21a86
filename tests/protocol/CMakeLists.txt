slb_add_test(NAME protocol_test
  SOURCES protocol_test.cc session_runner_test.cc kill_test.cc session_clock_test.cc order_test.cc
  DEPS slb_protocol SQLite::SQLite3
  LABELS protocol)

# Runs the built `slb` binary (session status, bad input) on temporary databases.
slb_add_test(NAME session_cli_test SOURCES session_cli_test.cc
  DEPS slb_protocol SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS protocol NEEDS slb)
# `slb session run` on a pseudo-terminal (forkpty): type-ahead, rest countdown, Ctrl-C, signals.
slb_add_test(NAME session_pty_test SOURCES session_pty_test.cc DEPS slb_store util LABELS protocol NEEDS slb)
