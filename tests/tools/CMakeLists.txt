find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# Tests of tools/dataset, tools/sim, tools/eval and the `skygvins sim|eval` commands.

# CTest fixture SIM_DATA: short simulated datasets for every scenario (seed 1, 60 s, sky 1 Hz)
# in ${CMAKE_BINARY_DIR}/testdata/<scenario>; tests that need them say FIXTURES SIM_DATA.
# Layout: proto/dataset.md.
set(SKYGVINS_TESTDATA_DIR ${CMAKE_BINARY_DIR}/testdata)
foreach(scenario street01 street02 street03 bridge01)
  add_test(NAME sim_data.${scenario}
    COMMAND $<TARGET_FILE:skygvins> sim --scenario ${scenario} --seed 1 --duration 60 --sky-rate 1
            --out ${SKYGVINS_TESTDATA_DIR}/${scenario} --quiet)
  set_tests_properties(sim_data.${scenario} PROPERTIES FIXTURES_SETUP SIM_DATA TIMEOUT 300 LABELS "fixture")
endforeach()

skygvins_add_test(dataset_test SOURCES dataset_io_test.cc DEPS skygvins::dataset LABELS unit)
skygvins_add_test(eval_test SOURCES eval_test.cc DEPS skygvins::eval LABELS unit)
skygvins_add_test(sim_test
  SOURCES world_test.cc imu_consistency_test.cc camera_projection_test.cc determinism_test.cc
  DEPS skygvins::sim LABELS unit TIMEOUT 600)
skygvins_add_test(sim_gnss_test SOURCES gnss_sim_test.cc DEPS skygvins::sim LABELS unit FIXTURES SIM_DATA TIMEOUT 600)
skygvins_add_test(sim_fixture_test SOURCES fixture_test.cc sky_render_test.cc DEPS skygvins::dataset skygvins::camera skygvins::sky
                  LABELS unit FIXTURES SIM_DATA)
target_link_libraries(sim_fixture_test PRIVATE ${OpenCV_LIBS})
add_test(NAME skygvins_eval_cli COMMAND ${CMAKE_COMMAND} -DSKYGVINS=$<TARGET_FILE:skygvins>
         -DWORK=${CMAKE_CURRENT_BINARY_DIR}/eval_cli -P ${CMAKE_CURRENT_SOURCE_DIR}/eval_cli_test.cmake)
set_tests_properties(skygvins_eval_cli PROPERTIES LABELS unit TIMEOUT 60)
# `skygvins spp` vs rnx2rtkp on the simulated RINEX (runs the built skygvins binary).
skygvins_add_test(sim_spp_rtklib_test SOURCES spp_rtklib_sim_test.cc DEPS skygvins::gnss LABELS unit
                  FIXTURES SIM_DATA TIMEOUT 300)
target_compile_definitions(sim_spp_rtklib_test PRIVATE SKYGVINS_EXE="$<TARGET_FILE:skygvins>")
add_dependencies(sim_spp_rtklib_test skygvins)
# Rendered forward-camera images: geometry, determinism, and the image front end against truth.
if(TARGET skygvins::vio)
  skygvins_add_test(sim_forward_images_test SOURCES forward_render_test.cc
                    DEPS skygvins::sim skygvins::vio skygvins::camera LABELS unit TIMEOUT 300)
  target_link_libraries(sim_forward_images_test PRIVATE ${OpenCV_LIBS})
endif()
