skygvins_add_test(vio_preintegration_test SOURCES preintegration_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 60)
skygvins_add_test(vio_factors_test SOURCES factors_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 60)
skygvins_add_test(vio_estimator_test SOURCES vio_estimator_test.cc DEPS skygvins::vio LABELS unit TIMEOUT 120)
