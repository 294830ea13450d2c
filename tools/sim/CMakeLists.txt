# skygvins::sim: the urban-canyon simulator behind `skygvins sim` (proto/dataset.md).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
skygvins_add_library(sim
  SOURCES world.cc scenario.cc trajectory.cc imu_sim.cc camera_sim.cc simulator.cc constellation.cc gnss_sim.cc sky_render.cc forward_render.cc forward_scene.cc
  DEPS ${OpenCV_LIBS}
  PUBLIC_DEPS skygvins::dataset skygvins::gnss skygvins::camera skygvins::common)
