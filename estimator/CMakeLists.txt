# The core: math only, no threads, sockets or files of its own.
# Modules: common -> {camera, gnss} -> sky -> vio -> fusion. gnss and sky do not depend on each other.
foreach(module common camera gnss sky vio fusion)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
