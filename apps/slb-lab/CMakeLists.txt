add_executable(slb-lab main.cc)
target_link_libraries(slb-lab PRIVATE slb_comm slb_protocol slb_sim slb_drivers Boost::program_options nlohmann_json::nlohmann_json)
