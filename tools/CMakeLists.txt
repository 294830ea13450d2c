# Offline tools: helper libraries in tools/<lib>/ (shared by tools and server) and the `skygvins` command.
file(GLOB SKYGVINS_TOOL_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(f ${SKYGVINS_TOOL_DIRS})
  get_filename_component(d ${f} DIRECTORY)
  add_subdirectory(${d})
endforeach()
