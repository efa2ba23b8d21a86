# slbalance: balance augmentation with wearable supernumerary robotic limbs.
# One library target per layer; dependencies point one way (the diagram: README.md, "Layers").
cmake_minimum_required(VERSION 3.25)
project(slbalance VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SLB_WERROR "Treat warnings as errors (on in CI)" OFF)
option(SLB_NATIVE "Optimise for the build machine (-march=native)" ON)
option(SLB_BUILD_TESTS "Build the test suite" ON)
option(SLB_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
# GCC 12 reports false -Wrestrict on std::string concatenation at -O2/-O3 (GCC bug 105329) and
# false -Wmaybe-uninitialized inside Eigen's and lcm-gen's inlined code with AVX-512.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict -Wno-maybe-uninitialized)
endif()
if(SLB_WERROR)
  add_compile_options(-Werror)
endif()
if(SLB_NATIVE)
  add_compile_options(-march=native)
endif()

# Where the data files live at run time unless SLB_DATA_DIR overrides it.
set(SLB_SOURCE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(SLB_SOURCE_PROTOCOLS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/protocols")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams program_options filesystem system)
# libsodium (Debian's libsodium-dev) ships a pkg-config file, no CMake config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(sodium REQUIRED IMPORTED_TARGET libsodium)

# LCM ships no CMake config: find the header, library and code generator directly.
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)
add_library(lcm::lcm UNKNOWN IMPORTED)
set_target_properties(lcm::lcm PROPERTIES IMPORTED_LOCATION "${LCM_LIBRARY}"
                                          INTERFACE_INCLUDE_DIRECTORIES "${LCM_INCLUDE_DIR}")

# xxHash (Debian's libxxhash-dev) ships no CMake config either: the stream digests' XXH3-64.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
add_library(xxhash::xxhash UNKNOWN IMPORTED)
set_target_properties(xxhash::xxhash PROPERTIES IMPORTED_LOCATION "${XXHASH_LIBRARY}"
                                                INTERFACE_INCLUDE_DIRECTORIES "${XXHASH_INCLUDE_DIR}")

if(SLB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(SLB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# slb_add_library(NAME name SOURCES ... DEPS ...): one library per layer, headers under lib/ or
# analysis/ included as "model/gen3.h", "analysis/stats/friedman.h", ...
function(slb_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/lib ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS})
endfunction()

# slb_add_test(NAME name SOURCES ... DEPS ...): a GoogleTest executable registered with ctest.
function(slb_add_test)
  if(NOT SLB_BUILD_TESTS)
    return()
  endif()
  # SERIAL: a timing test that must not share the machine with other tests (ctest -j).
  # NEEDS: executables the test runs (built first); DEFINES: extra compile definitions.
  cmake_parse_arguments(ARG "SERIAL" "NAME" "SOURCES;DEPS;LABELS;NEEDS;DEFINES" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(${ARG_NAME} PRIVATE
    SLB_TEST_DATA_DIR="${SLB_SOURCE_DATA_DIR}" SLB_TEST_PROTOCOLS_DIR="${SLB_SOURCE_PROTOCOLS_DIR}"
    SLB_BINARY_DIR="${PROJECT_BINARY_DIR}" ${ARG_DEFINES})
  if(ARG_NEEDS)
    add_dependencies(${ARG_NAME} ${ARG_NEEDS})
  endif()
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}" RUN_SERIAL ${ARG_SERIAL})
endfunction()

# slb_add_benchmark(NAME name SOURCES ... DEPS ...): a Google Benchmark executable (not a test).
function(slb_add_benchmark)
  if(NOT SLB_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark Threads::Threads)
endfunction()

add_subdirectory(protocols)
add_subdirectory(lib)
add_subdirectory(analysis)
add_subdirectory(apps)
if(SLB_BUILD_TESTS)
  add_subdirectory(tests)
endif()
