# Helpers shared by every folder. Keep them small.

# Compile options for our own targets only (third-party headers are SYSTEM includes).
function(skygvins_target_options tgt)
  target_compile_options(${tgt} PRIVATE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> -Wnon-virtual-dtor)
  if(SKYGVINS_WERROR)
    target_compile_options(${tgt} PRIVATE -Werror)
  endif()
  if(SKYGVINS_SANITIZE STREQUAL "address")
    target_compile_options(${tgt} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${tgt} PRIVATE -fsanitize=address,undefined)
  elseif(SKYGVINS_SANITIZE STREQUAL "thread")
    target_compile_options(${tgt} PRIVATE -fsanitize=thread)
    target_link_options(${tgt} PRIVATE -fsanitize=thread)
  endif()
  if(SKYGVINS_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # Coverage-instrument the code under test too (not only the fuzz entry point), so libFuzzer
    # sees edges inside the parsers; ASan/UBSan everywhere in a fuzz build.
    target_compile_options(${tgt} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
    target_link_options(${tgt} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# skygvins_add_library(name SOURCES a.cc b.cc DEPS x y [PUBLIC_DEPS p q])
# Creates skygvins_<name>, aliased skygvins::<name>. Include root is the repo root,
# so headers are included as "estimator/gnss/spp.h".
function(skygvins_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PUBLIC_DEPS" ${ARGN})
  add_library(skygvins_${name} STATIC ${ARG_SOURCES})
  add_library(skygvins::${name} ALIAS skygvins_${name})
  target_include_directories(skygvins_${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(skygvins_${name} PRIVATE ${ARG_DEPS} PUBLIC ${ARG_PUBLIC_DEPS})
  skygvins_target_options(skygvins_${name})
  set_property(GLOBAL APPEND PROPERTY SKYGVINS_LIBRARIES skygvins_${name})
endfunction()

# skygvins_add_test(name SOURCES a_test.cc DEPS skygvins::gnss [LABELS unit] [TIMEOUT s] [FIXTURES SIM_DATA])
# One GoogleTest executable; every TEST() becomes a ctest case. Tests run with the
# repo root as working directory, so ../shared/data resolves as documented.
function(skygvins_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS;FIXTURES" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if(NOT TARGET skygvins_test_paths)
    # The tree paths live in one generated file, not on each test's command line (tests/test_paths.h):
    # test objects then do not depend on the checkout's location and ccache shares them.
    configure_file(${PROJECT_SOURCE_DIR}/tests/test_paths.cc.in ${PROJECT_BINARY_DIR}/tests/test_paths.cc @ONLY)
    add_library(skygvins_test_paths STATIC ${PROJECT_BINARY_DIR}/tests/test_paths.cc)
    target_include_directories(skygvins_test_paths PRIVATE ${PROJECT_SOURCE_DIR})
    skygvins_target_options(skygvins_test_paths)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} skygvins_test_paths GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  # A relative name: found through the include path above, so the command line holds no absolute path.
  target_compile_options(${name} PRIVATE -include tests/test_paths.h)
  skygvins_target_options(${name})
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 120
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}" FIXTURES_REQUIRED "${ARG_FIXTURES}")
endfunction()

# The core (estimator/) must never link DDS or HTTP: it is a library of math only.
function(skygvins_check_core_isolation)
  get_property(libs GLOBAL PROPERTY SKYGVINS_LIBRARIES)
  foreach(lib ${libs})
    get_target_property(src ${lib} SOURCE_DIR)
    if(src MATCHES "/estimator/")
      get_target_property(deps ${lib} LINK_LIBRARIES)
      if(deps)
        foreach(d ${deps})
          if(d MATCHES "fastrtps|fastcdr|httplib|nlohmann")
            message(FATAL_ERROR "${lib} (estimator core) links ${d}: the core must not depend on DDS, HTTP or JSON")
          endif()
        endforeach()
      endif()
    endif()
  endforeach()
endfunction()

# skygvins_add_fuzz_target(name SOURCES fuzz_x.cc DEPS skygvins::gnss CORPUS dir)
# The source defines `extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t)`.
# Always builds <name>_replay, which feeds every file of CORPUS to it, as an ordinary ctest
# (so the corpus runs under GCC in CI). With -DSKYGVINS_FUZZ=ON and clang, also builds the
# libFuzzer binary <name> (run: build/.../<name> CORPUS_DIR -max_total_time=60).
function(skygvins_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "CORPUS" "SOURCES;DEPS" ${ARGN})
  add_executable(${name}_replay ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/fuzz_replay_main.cc)
  target_include_directories(${name}_replay PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(${name}_replay PRIVATE ${ARG_DEPS})
  skygvins_target_options(${name}_replay)
  add_test(NAME fuzz_replay.${name} COMMAND ${name}_replay ${ARG_CORPUS})
  set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
  if(SKYGVINS_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(${name} ${ARG_SOURCES})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
    target_link_libraries(${name} PRIVATE ${ARG_DEPS})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endif()
endfunction()

# Adds each listed subfolder that has a CMakeLists.txt. The CONFIGURE_DEPENDS glob makes an
# existing build directory re-configure by itself when a folder gains its CMakeLists.txt.
function(skygvins_add_optional_subdirs)
  foreach(dir ${ARGN})
    file(GLOB probe CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    if(probe)
      add_subdirectory(${dir})
    endif()
  endforeach()
endfunction()
