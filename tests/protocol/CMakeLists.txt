slb_add_test(NAME protocol_test
  SOURCES protocol_test.cc session_runner_test.cc kill_test.cc
  DEPS slb_protocol
  LABELS protocol)

