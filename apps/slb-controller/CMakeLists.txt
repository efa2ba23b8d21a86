add_executable(slb-controller main.cc)
target_link_libraries(slb-controller PRIVATE slb_comm slb_control Boost::program_options nlohmann_json::nlohmann_json)
