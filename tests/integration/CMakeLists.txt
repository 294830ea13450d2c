# Integration: the real server over real DDS (loopback/SHM, random domain) and HTTP on 127.0.0.1,
# two replayed simulated robots (fixture SIM_DATA), read through the C++ SDK CLI and the Python client,
# every response checked against proto/openapi.yaml.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_executable(yaml2json yaml2json.cc)
target_link_libraries(yaml2json PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
skygvins_target_options(yaml2json)

set(openapi_json ${CMAKE_CURRENT_BINARY_DIR}/openapi.json)
add_custom_command(OUTPUT ${openapi_json}
  COMMAND yaml2json ${PROJECT_SOURCE_DIR}/proto/openapi.yaml ${openapi_json}
  DEPENDS yaml2json ${PROJECT_SOURCE_DIR}/proto/openapi.yaml VERBATIM)
add_custom_target(openapi_json ALL DEPENDS ${openapi_json})

if(TARGET skygvins-server)
  # Shared memory, and the same test over loopback UDP (127.0.0.1 only; ~17 s each). The domain is
  # random in 1..100 so that no RTPS port falls into the kernel's ephemeral port range, where any
  # process's outgoing UDP socket could hold it (bench/api/svc_common.py pick_domain).
  foreach(transport shm udp)
    add_test(NAME integration.service_${transport}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/service_test.py --bin ${PROJECT_BINARY_DIR}
              --data ${PROJECT_BINARY_DIR}/testdata --spec ${openapi_json} --transport ${transport}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(integration.service_${transport} PROPERTIES TIMEOUT 240 LABELS integration
      FIXTURES_REQUIRED SIM_DATA RUN_SERIAL TRUE)
  endforeach()
endif()
