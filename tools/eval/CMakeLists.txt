# skygvins::eval: ATE / RPE with evo's definitions and PNG plots (skygvins eval).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
skygvins_add_library(eval
  SOURCES eval.cc plot.cc
  DEPS ${OpenCV_LIBS}
  PUBLIC_DEPS skygvins::dataset)
