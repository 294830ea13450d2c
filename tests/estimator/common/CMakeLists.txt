skygvins_add_test(common_test SOURCES geodesy_test.cc sat_id_test.cc DEPS skygvins::common LABELS unit)
