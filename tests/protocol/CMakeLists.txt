slb_add_test(NAME protocol_test
  SOURCES protocol_test.cc session_runner_test.cc kill_test.cc session_clock_test.cc order_test.cc
  DEPS slb_protocol SQLite::SQLite3
  LABELS protocol)

# Runs the built `slb` binary (session status, bad input) on temporary databases.
slb_add_test(NAME session_cli_test SOURCES session_cli_test.cc
  DEPS slb_protocol SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS protocol NEEDS slb)
# `slb session run` on a pseudo-terminal (forkpty): type-ahead, rest countdown, Ctrl-C, signals.
slb_add_test(NAME session_pty_test SOURCES session_pty_test.cc DEPS slb_store util LABELS protocol NEEDS slb)
# The fixed experimenter's screen on a pseudo-terminal (80 x 24, 160 x 45) with the real slb-lab and
# slb-controller, read by a terminal emulator; line mode at 70 columns, piped, and on a resize
# (SERIAL: the 1 kHz processes and the stream rates it colours).
slb_add_test(NAME session_screen_test SOURCES session_screen_test.cc
  DEPS slb_store slb_comm util LABELS protocol SERIAL NEEDS slb slb-lab slb-controller)
