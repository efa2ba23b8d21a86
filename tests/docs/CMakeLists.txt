# The READMEs held to the tree and to CMake (they read the source tree; they link nothing of lib/).
slb_add_test(NAME docs_readme_tables_test SOURCES readme_tables_test.cc DEPS slb_common LABELS docs
  DEFINES SLB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
slb_add_test(NAME docs_layers_test SOURCES layers_test.cc DEPS slb_common LABELS docs
  DEFINES SLB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The code held to a rule of issue 20: no function over 80 lines in lib/lab or lib/protocol, as
# scripts/function-lengths measures it (its header says how, and what it cannot see). The
# self-test checks the measure on snippets of known length.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME docs_function_lengths_self_test
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function-lengths --self-test)
set_tests_properties(docs_function_lengths_self_test PROPERTIES LABELS docs)
add_test(NAME docs_function_lengths_test
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function-lengths --max 80
    ${PROJECT_SOURCE_DIR}/lib/lab ${PROJECT_SOURCE_DIR}/lib/protocol)
set_tests_properties(docs_function_lengths_test PROPERTIES LABELS docs)
