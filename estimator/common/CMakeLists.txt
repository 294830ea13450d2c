find_package(Eigen3 3.3 REQUIRED NO_MODULE)
skygvins_add_library(common
  SOURCES sat_id.cc geodesy.cc
  PUBLIC_DEPS Eigen3::Eigen)
