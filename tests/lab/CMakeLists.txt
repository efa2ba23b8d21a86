# The lcm lab end to end: slb-lab and slb-controller processes, `slb session run --lab lcm`.
slb_add_test(NAME lab_lcm_session_test SOURCES lcm_session_test.cc
  DEPS slb_store slb_comm SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS lab NEEDS slb slb-lab slb-controller)

# Issue 9 with the real runner, lab and controller: the runner killed or frozen mid-trial, and
# absurd or foreign messages kept out of the recording (SERIAL: timing).
slb_add_test(NAME lab_lcm_safety_test SOURCES lcm_safety_test.cc
  DEPS slb_store slb_comm SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS lab SERIAL NEEDS slb slb-lab slb-controller)

# Issue 19: hostile raw datagrams on the real socket against the real lab, controller and runner
# during a session of Comp trials (about a minute; SERIAL: timing).
slb_add_test(NAME lab_datagram_fuzz_test SOURCES datagram_fuzz_test.cc
  DEPS slb_store slb_comm SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS lab SERIAL NEEDS slb slb-lab slb-controller)

# The lab topology on real sockets: slb-lab --arms kortex + slb-controller --arm-backend kortex +
# `slb session run --lab lcm`, one Comp trial, against the same session with the arms over LCM.
slb_add_test(NAME lab_kortex_lcm_session_test SOURCES kortex_lcm_session_test.cc
  DEPS slb_store slb_comm nlohmann_json::nlohmann_json LABELS long SERIAL NEEDS slb slb-lab slb-controller)

# The pieces of lib/lab tested directly, in process: the stop rules, the wire-to-record
# conversion, the LCM executor against a scripted lab on a memq:// bus, the in-process executor.
slb_add_test(NAME lab_test SOURCES stop_rules_test.cc wire_record_test.cc live_com_sup_test.cc lcm_trial_test.cc
          stream_tally_test.cc
          fault_report_test.cc
  DEPS slb_lab SQLite::SQLite3 LABELS lab)

# Issue 23: what a process without the lab key can do to the real lab and controller, without a
# key and with one (the rogue trial, the absent controller, spoofed motion capture, the re-stamped
# heartbeat; SERIAL: timing).
slb_add_test(NAME lab_key_safety_test SOURCES lab_key_safety_test.cc
  DEPS slb_comm slb_model nlohmann_json::nlohmann_json LABELS lab SERIAL NEEDS slb-lab slb-controller)

# Issue 23: the lab on two machines (two network namespaces joined by a veth link, made by the test
# as root and removed after), the lab's clock 2.5 s ahead and drifting 50 ppm (SERIAL: timing).
slb_add_test(NAME lab_netns_session_test SOURCES netns_session_test.cc
  DEPS slb_store slb_comm SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS lab SERIAL NEEDS slb slb-lab slb-controller)
slb_add_benchmark(NAME stream_tally_benchmark SOURCES stream_tally_benchmark.cc DEPS slb_lab)
