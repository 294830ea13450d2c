# skygvins-server: DDS readers -> per-robot estimator workers -> HTTP/JSON API.
# The core builds on its own; the estimator binding needs estimator/fusion and tools/dataset.
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# Everything but the estimator binding: testable on its own.
skygvins_add_library(server_core
  SOURCES config.cc validate.cc auth.cc rate_limiter.cc event_hub.cc robot.cc fleet.cc dds_ingest.cc
          http_api.cc sky_render.cc
  DEPS yaml-cpp PkgConfig::CPPHTTPLIB ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  PUBLIC_DEPS skygvins::dds skygvins::api)
if(EXISTS ${PROJECT_SOURCE_DIR}/web)
  target_compile_definitions(skygvins_server_core PRIVATE SKYGVINS_DEFAULT_WEB_ROOT="${PROJECT_SOURCE_DIR}/web")
endif()
if(NOT TARGET skygvins::fusion OR NOT TARGET skygvins::dataset)
  message(STATUS "server: skygvins-server waits for estimator/fusion and tools/dataset")
  return()
endif()
# The one place the server meets the estimator.
skygvins_add_library(server_estimator SOURCES fusion_port.cc rig.cc
  DEPS skygvins::dataset
  PUBLIC_DEPS skygvins::server_core skygvins::fusion)

add_executable(skygvins-server main.cc)
target_link_libraries(skygvins-server PRIVATE skygvins::server_estimator)
skygvins_target_options(skygvins-server)
install(TARGETS skygvins-server RUNTIME DESTINATION bin)
