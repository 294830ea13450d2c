cmake_minimum_required(VERSION 3.22)
project(skygvins VERSION 0.1.0 LANGUAGES C CXX)

# Sky-GVINS localization service. See README.md and DESIGN notes in the issues.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SKYGVINS_WERROR "Treat warnings as errors on our own targets" ON)
option(SKYGVINS_SANITIZE "Build with sanitizers: empty, 'address' (ASan+UBSan) or 'thread'" "")
option(SKYGVINS_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(SKYGVINS_BUILD_TESTS "Build tests" ON)
option(SKYGVINS_BUILD_BENCH "Build benchmarks" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SkygvinsHelpers)

# Absolute path to the shared real data (used by tests only; the product never needs it).
set(SKYGVINS_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the real recorded test data (tests only)")

if(SKYGVINS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Each folder joins the build once it has content (folders are added by separate work items).
skygvins_add_optional_subdirs(estimator proto tools server client_sdk web)
# bench/ before tests/: tests smoke-run bench executables (e.g. vio_run) and check `if(TARGET ...)`.
if(SKYGVINS_BUILD_BENCH)
  skygvins_add_optional_subdirs(bench)
endif()
if(SKYGVINS_BUILD_TESTS)
  skygvins_add_optional_subdirs(tests)
endif()

skygvins_check_core_isolation()
