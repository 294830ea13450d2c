find_package(OpenCV REQUIRED COMPONENTS core)
list(APPEND SKYGVINS_CMD_DEPS skygvins::fusion skygvins::dataset skygvins::gnss ${OpenCV_LIBS})
