slb_add_library(NAME slb_comm
  SOURCES translate.cc trial_wire.cc wire_check.cc bus_trust.cc plausible.cc lcm_datagram.cc bus.cc lcm_log.cc lab_key.cc bus_options.cc message_auth.cc clock_sync.cc clock_exchange.cc
  DEPS slb_control slb_drivers slb_lcm_msgs nlohmann_json::nlohmann_json Threads::Threads lcm::lcm PkgConfig::sodium)
