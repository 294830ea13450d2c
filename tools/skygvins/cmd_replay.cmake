# `skygvins replay`: dataset -> DDS (service area).
find_package(OpenCV REQUIRED COMPONENTS core)
list(APPEND SKYGVINS_CMD_DEPS skygvins::dds skygvins::dataset skygvins::gnss ${OpenCV_LIBS})
