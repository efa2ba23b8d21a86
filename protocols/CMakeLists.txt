# LCM message definitions -> C++ headers, generated at build time (never committed).
# Headers are included as "slb_lcm/<type>.hpp" through the slb_lcm_msgs interface target.
file(GLOB SLB_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lcm/*.lcm)
set(SLB_LCM_OUT ${CMAKE_BINARY_DIR}/generated)
set(SLB_LCM_HEADERS "")
foreach(f ${SLB_LCM_FILES})
  get_filename_component(type ${f} NAME_WE)
  list(APPEND SLB_LCM_HEADERS ${SLB_LCM_OUT}/slb_lcm/${type}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${SLB_LCM_HEADERS}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${SLB_LCM_OUT} ${SLB_LCM_FILES}
  DEPENDS ${SLB_LCM_FILES}
  COMMENT "lcm-gen: C++ headers for the slbalance messages")
add_custom_target(slb_lcm_gen DEPENDS ${SLB_LCM_HEADERS})
add_library(slb_lcm_msgs INTERFACE)
add_dependencies(slb_lcm_msgs slb_lcm_gen)
target_include_directories(slb_lcm_msgs SYSTEM INTERFACE ${SLB_LCM_OUT})
target_link_libraries(slb_lcm_msgs INTERFACE lcm::lcm)
