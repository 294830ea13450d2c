# Benchmarks: Google Benchmark programs (bench/<name>/) and scripts that compare against peers.
find_package(benchmark QUIET)
file(GLOB SKYGVINS_BENCH_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(f ${SKYGVINS_BENCH_DIRS})
  get_filename_component(d ${f} DIRECTORY)
  add_subdirectory(${d})
endforeach()
