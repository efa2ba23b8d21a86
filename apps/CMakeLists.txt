# Executables. They parse arguments and call the libraries; they hold no logic of their own.
foreach(app slb slb-controller slb-lab)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${app}/CMakeLists.txt)
    add_subdirectory(${app})
  endif()
endforeach()
