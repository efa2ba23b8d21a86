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
# Python bindings for the lab's tools (python/slb_lcm/<type>.py: encode/decode with the standard
# library only; subscribing needs LCM's Python module). Built with everything (ALL).
set(SLB_LCM_PYTHON "")
foreach(f ${SLB_LCM_FILES})
  get_filename_component(type ${f} NAME_WE)
  list(APPEND SLB_LCM_PYTHON ${SLB_LCM_OUT}/python/slb_lcm/${type}.py)
endforeach()
add_custom_command(
  OUTPUT ${SLB_LCM_PYTHON} ${SLB_LCM_OUT}/python/slb_lcm/__init__.py
  COMMAND ${LCM_GEN} --python --ppath ${SLB_LCM_OUT}/python ${SLB_LCM_FILES}
  DEPENDS ${SLB_LCM_FILES}
  COMMENT "lcm-gen: Python bindings for the slbalance messages")
add_custom_target(slb_lcm_gen ALL DEPENDS ${SLB_LCM_HEADERS} ${SLB_LCM_PYTHON})
set(SLB_LCM_PYTHON_DIR ${SLB_LCM_OUT}/python CACHE INTERNAL "the generated Python bindings (slb_lcm package)")

# A jar of the types for lcm-spy, only where Debian's liblcm-java (lcm.jar) and a JDK are installed;
# nothing requires it. lcm-spy finds the types on its CLASSPATH: CLASSPATH=build/generated/slb_lcm.jar lcm-spy
find_file(SLB_LCM_JAR_DEP lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
find_package(Java COMPONENTS Development QUIET)
if(SLB_LCM_JAR_DEP AND Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE)
  set(SLB_LCM_JAVA_DIR ${SLB_LCM_OUT}/java)
  add_custom_command(
    OUTPUT ${SLB_LCM_OUT}/slb_lcm.jar
    COMMAND ${CMAKE_COMMAND} -E remove_directory ${SLB_LCM_JAVA_DIR}
    COMMAND ${LCM_GEN} --java --jpath ${SLB_LCM_JAVA_DIR}/src ${SLB_LCM_FILES}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${SLB_LCM_JAVA_DIR}/classes
    COMMAND ${CMAKE_COMMAND} -DJAVAC=${Java_JAVAC_EXECUTABLE} -DCLASSPATH=${SLB_LCM_JAR_DEP}
            -DSRC=${SLB_LCM_JAVA_DIR}/src -DOUT=${SLB_LCM_JAVA_DIR}/classes -P ${CMAKE_CURRENT_SOURCE_DIR}/javac.cmake
    COMMAND ${Java_JAR_EXECUTABLE} cf ${SLB_LCM_OUT}/slb_lcm.jar -C ${SLB_LCM_JAVA_DIR}/classes .
    DEPENDS ${SLB_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/javac.cmake
    COMMENT "lcm-gen --java + javac: slb_lcm.jar for lcm-spy")
  add_custom_target(slb_lcm_jar ALL DEPENDS ${SLB_LCM_OUT}/slb_lcm.jar)
  message(STATUS "slb_lcm.jar for lcm-spy: built (liblcm-java found)")
else()
  message(STATUS "slb_lcm.jar for lcm-spy: not built (install Debian's liblcm-java and a JDK to have it)")
endif()
add_library(slb_lcm_msgs INTERFACE)
add_dependencies(slb_lcm_msgs slb_lcm_gen)
target_include_directories(slb_lcm_msgs SYSTEM INTERFACE ${SLB_LCM_OUT})
target_link_libraries(slb_lcm_msgs INTERFACE lcm::lcm)
# lcm-gen's C++ encodes and decodes a double through an int64_t pointer (lcm_coretypes.h,
# __double_encode_array / __double_decode_array): a strict-aliasing violation. With it, GCC -O2
# forwarded a value-initialised message's zeros past the decode (every arm status read as q = 0,
# qd = 0 in tests/comm/safety_test.cc), and it may as well reorder an encode's loads before the
# stores that set the fields. Every user of the messages is compiled without that assumption.
target_compile_options(slb_lcm_msgs INTERFACE -fno-strict-aliasing)
