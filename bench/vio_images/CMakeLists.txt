# VIO from rendered forward-camera images (issue 5): vio_images_run, and run_vio_images_bench.sh which
# compares it with the track-fed vio_run on the same datasets.
if(TARGET skygvins::vio_bench)
  find_package(OpenCV REQUIRED COMPONENTS core)
  add_executable(vio_images_run vio_images_run.cc)
  target_link_libraries(vio_images_run PRIVATE skygvins::vio_bench skygvins::camera ${OpenCV_LIBS})
  target_include_directories(vio_images_run PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  skygvins_target_options(vio_images_run)
endif()
# Smoke run of the bench script on 12 s of street01 seed 1 (the measurement: 300 s, seeds 1 and 90210).
if(TARGET vio_images_run AND TARGET vio_run AND TARGET skygvins AND SKYGVINS_BUILD_TESTS)
  add_test(NAME bench_vio_images.smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_vio_images_bench.sh ${CMAKE_BINARY_DIR} 12 1 street01)
  set_tests_properties(bench_vio_images.smoke PROPERTIES LABELS "bench" TIMEOUT 300
                       ENVIRONMENT "BENCH_VIO_IMAGES_OUT=${CMAKE_CURRENT_BINARY_DIR}/smoke"
                       PASS_REGULAR_EXPRESSION "street01 +1 +[0-9.]+ +[0-9.]+ +[0-9.]+ +[0-9.]+")
endif()
# Render cost per frame against its peers (PNG encoding, the track simulator's frame, the front end).
if(benchmark_FOUND AND TARGET skygvins::sim AND TARGET skygvins::vio)
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  add_executable(forward_render_bench forward_render_bench.cc)
  target_include_directories(forward_render_bench PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(forward_render_bench PRIVATE skygvins::sim skygvins::vio skygvins::camera benchmark::benchmark
                        ${OpenCV_LIBS})
  skygvins_target_options(forward_render_bench)
  if(SKYGVINS_BUILD_TESTS)
    # Smoke run only (never asserts times).
    add_test(NAME bench_smoke.forward_render_bench COMMAND forward_render_bench --benchmark_min_time=0.01)
    set_tests_properties(bench_smoke.forward_render_bench PROPERTIES TIMEOUT 120 LABELS bench)
  endif()
endif()
# Track accuracy of the image front end against rendered depth and true poses (no VIO).
if(TARGET skygvins::sim AND TARGET skygvins::vio)
  find_package(OpenCV REQUIRED COMPONENTS core)
  add_executable(front_end_accuracy front_end_accuracy.cc)
  target_include_directories(front_end_accuracy PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_link_libraries(front_end_accuracy PRIVATE skygvins::sim skygvins::vio skygvins::camera skygvins::dataset ${OpenCV_LIBS})
  skygvins_target_options(front_end_accuracy)
endif()
# Issue 5 acceptance, short: `skygvins run --mode vio --images` on 30 s of rendered street01 within 2x the
# ATE of the same run from the feature tracks (the 300 s comparison: run_vio_images_bench.sh).
if(TARGET skygvins AND SKYGVINS_BUILD_TESTS)
  add_test(NAME vio_images.images_vs_tracks
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/images_vs_tracks_test.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/images_vs_tracks 30)
  set_tests_properties(vio_images.images_vs_tracks PROPERTIES LABELS integration TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "PASS: images/tracks" FAIL_REGULAR_EXPRESSION "FAIL:")
endif()
