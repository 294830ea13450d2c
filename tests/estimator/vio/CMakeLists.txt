skygvins_add_test(vio_preintegration_test SOURCES preintegration_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 60)
skygvins_add_test(vio_factors_test SOURCES factors_test.cc window_covariance_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 60)
skygvins_add_test(vio_estimator_test SOURCES vio_estimator_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 120)
# Fixture accuracy test: not yet registered on main (fails on the simulator's datasets; see
# the VIO report). Enable with -DSKYGVINS_VIO_DATASET_TEST=ON.
if(TARGET skygvins::dataset AND SKYGVINS_VIO_DATASET_TEST)
  skygvins_add_test(vio_dataset_test SOURCES vio_dataset_test.cc DEPS skygvins::vio_bench
                    LABELS integration TIMEOUT 300 FIXTURES SIM_DATA)
endif()
if(TARGET vio_run)
  # Smoke run of the bench executable on a short fixture (the 5-minute runs: bench/vio/run_vio_bench.sh).
  add_test(NAME vio_run_smoke
    COMMAND $<TARGET_FILE:vio_run> --dataset ${CMAKE_BINARY_DIR}/testdata/street02 --max-seconds 15
            --out ${CMAKE_BINARY_DIR}/vio_run_smoke.tum --timing ${CMAKE_BINARY_DIR}/vio_run_smoke_timing.csv)
  set_tests_properties(vio_run_smoke PROPERTIES FIXTURES_REQUIRED SIM_DATA TIMEOUT 120 LABELS integration
                       PASS_REGULAR_EXPRESSION "ATE se3")
endif()
# Gauge nullspace of the marginalization prior and the KLT/RANSAC front end on synthetic images.
skygvins_add_test(vio_marginalization_gauge_test SOURCES marginalization_gauge_test.cc DEPS skygvins::vio
                  LABELS unit TIMEOUT 120)
skygvins_add_test(vio_feature_tracker_test SOURCES feature_tracker_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 120)
skygvins_add_test(vio_scale_refinement_test SOURCES scale_refinement_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 60)
skygvins_add_test(vio_first_estimates_test SOURCES first_estimates_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 60)
