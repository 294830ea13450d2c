# Tests mirror sources: tests/estimator/<module>/<file>_test.cc, tests/tools, tests/server, ...
foreach(dir estimator/common estimator/camera estimator/gnss estimator/sky estimator/vio estimator/fusion
            tools server client_sdk integration web fuzz deploy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
