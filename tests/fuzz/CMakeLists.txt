# Fuzz targets: each area adds a <area>.cmake here (see cmake/SkygvinsHelpers.cmake,
# skygvins_add_fuzz_target); seed corpora live in corpus/<target>/.
file(GLOB SKYGVINS_FUZZ_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${SKYGVINS_FUZZ_PARTS})
  include(${part})
endforeach()
