find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
list(APPEND SKYGVINS_CMD_DEPS skygvins::sky skygvins::camera opencv_core opencv_imgproc opencv_imgcodecs)
