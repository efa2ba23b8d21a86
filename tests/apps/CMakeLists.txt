# The binaries' command-line conventions: --version, --help on stdout, errors on stderr with a
# non-zero exit, start-up lines, printable names (runs the built slb, slb-lab and slb-controller).
if(TARGET slb AND TARGET slb-lab AND TARGET slb-controller)
  slb_add_test(NAME cli_conventions_test SOURCES cli_conventions_test.cc DEPS slb_common slb_comm LABELS apps)
  if(TARGET cli_conventions_test)
    add_dependencies(cli_conventions_test slb slb-lab slb-controller)
    target_compile_definitions(cli_conventions_test PRIVATE SLB_VERSION_TEXT="slbalance ${PROJECT_VERSION}")
  endif()
endif()
