# Offline tools: helper libraries in tools/<lib>/ (shared by tools and server) and the `skygvins` command.
file(GLOB SKYGVINS_TOOL_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${SKYGVINS_TOOL_DIRS})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
