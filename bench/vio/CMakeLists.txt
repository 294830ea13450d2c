# VIO accuracy/speed runner: vio_run --dataset DIR --out est.tum (see run_vio_bench.sh).
if(TARGET skygvins::dataset AND TARGET skygvins::vio)
  skygvins_add_library(vio_bench SOURCES vio_dataset_run.cc
    DEPS skygvins::camera
    PUBLIC_DEPS skygvins::vio skygvins::dataset)
  add_executable(vio_run vio_run.cc)
  target_link_libraries(vio_run PRIVATE skygvins::vio_bench)
  target_include_directories(vio_run PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  skygvins_target_options(vio_run)
endif()
