# slb_protocol: protocol files, progress, the session runner, the session commands and the consoles.
slb_add_library(NAME slb_protocol
  SOURCES screen.cc tty.cc protocol.cc progress.cc session_runner.cc terminal_console.cc session_commands.cc
  DEPS slb_common slb_store slb_lab nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus Threads::Threads)
