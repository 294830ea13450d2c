# Dashboard tests (web/). Node and chromium come from scripts/deps/web.txt.
find_program(SKYGVINS_NODE node)
if(NOT SKYGVINS_NODE)
  message(WARNING "tests/web: node not found (scripts/deps/web.txt); dashboard tests not added")
  return()
endif()

# Pure modules (SSE parser, JSON readers, sky-plot projection) under node's test runner.
add_test(NAME web.unit
  COMMAND ${SKYGVINS_NODE} --experimental-detect-module --test ${CMAKE_CURRENT_SOURCE_DIR}/unit_test.mjs
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# No CDN: no absolute URL anywhere in web/, every referenced file present, vendored LICENSEs.
add_test(NAME web.static
  COMMAND ${SKYGVINS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/static_check.mjs ${PROJECT_SOURCE_DIR}/web
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(web.unit web.static PROPERTIES LABELS "web;unit" TIMEOUT 60)

# The real thing: skygvins-server serving web/, `skygvins replay` of a simulated dataset over
# Fast DDS, headless chromium through playwright-core. Screenshots: build/tests/web/artifacts/.
if(TARGET skygvins-server AND TARGET skygvins)
  add_test(NAME web.dashboard_browser
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.sh
            --server $<TARGET_FILE:skygvins-server> --skygvins $<TARGET_FILE:skygvins>
            --dataset ${CMAKE_BINARY_DIR}/testdata/street02
            --out ${CMAKE_CURRENT_BINARY_DIR}/artifacts
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(web.dashboard_browser PROPERTIES
    LABELS "web;e2e" TIMEOUT 480 FIXTURES_REQUIRED SIM_DATA
    # It starts a server and replays: keep it off the cores other heavy tests use at the same time.
    RUN_SERIAL TRUE)
else()
  message(STATUS "tests/web: browser test needs the skygvins-server and skygvins targets")
endif()
