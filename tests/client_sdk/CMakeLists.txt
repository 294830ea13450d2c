# Client SDK: C++ client against real local servers, the Python client, and the installed package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
skygvins_add_test(client_sdk_test SOURCES client_test.cc
  DEPS skygvins::client PkgConfig::CPPHTTPLIB LABELS client_sdk TIMEOUT 60)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME client_sdk.python_client
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python_client_test.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(client_sdk.python_client PROPERTIES TIMEOUT 60 LABELS client_sdk
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/client_sdk/python")

# find_package(skygvins) -> skygvins::client from an installed tree, in a separate project.
add_test(NAME client_sdk.install_and_consume
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_test -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(client_sdk.install_and_consume PROPERTIES TIMEOUT 300 LABELS client_sdk)
