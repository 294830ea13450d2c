# Benchmarks: Google Benchmark programs (bench/<name>/) and scripts that compare against peers.
find_package(benchmark QUIET)
file(GLOB SKYGVINS_BENCH_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${SKYGVINS_BENCH_DIRS})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
