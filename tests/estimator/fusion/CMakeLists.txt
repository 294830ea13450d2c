skygvins_add_test(fusion_test
  SOURCES options_test.cc reorder_buffer_test.cc health_test.cc gnss_frontend_test.cc gnss_factors_test.cc sky_gate_test.cc global_aligner_test.cc gnss_window_provider_test.cc estimator_test.cc
  DEPS skygvins::fusion
  LABELS unit
  TIMEOUT 120)
# The facade on the simulator's fixture datasets (VIO, yaw/anchor recovery, NLOS bookkeeping, outage).
if(TARGET skygvins::dataset)
  find_package(OpenCV REQUIRED COMPONENTS core)
  skygvins_add_test(fusion_dataset_test
    SOURCES estimator_dataset_test.cc
    DEPS skygvins::fusion skygvins::dataset
    LABELS unit
    TIMEOUT 240
    FIXTURES SIM_DATA)
  target_link_libraries(fusion_dataset_test PRIVATE ${OpenCV_LIBS})
endif()
