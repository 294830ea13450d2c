# One executable; each subcommand lives in its own cmd_<name>.cc that registers itself
# (see command.h) and lists its libraries in cmd_<name>.cmake as SKYGVINS_CMD_DEPS.
file(GLOB SKYGVINS_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
file(GLOB SKYGVINS_CMD_CMAKES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cmake)
set(SKYGVINS_CMD_DEPS "")
foreach(f ${SKYGVINS_CMD_CMAKES})
  include(${f})
endforeach()
add_executable(skygvins main.cc command.cc ${SKYGVINS_CMD_SOURCES})
target_include_directories(skygvins PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_link_libraries(skygvins PRIVATE ${SKYGVINS_CMD_DEPS})
skygvins_target_options(skygvins)
