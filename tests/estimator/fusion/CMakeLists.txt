skygvins_add_test(fusion_test
  SOURCES options_test.cc reorder_buffer_test.cc health_test.cc gnss_frontend_test.cc gnss_factors_test.cc sky_gate_test.cc global_aligner_test.cc estimator_test.cc
  DEPS skygvins::fusion
  LABELS unit
  TIMEOUT 120)
