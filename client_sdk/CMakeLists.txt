# Client SDK: skygvins::api (the API types and their JSON, shared with the server), skygvins::client
# (HTTP client), skygvins-cli, and a dependency-free Python module (python/skygvins_client.py).
# Installed as a CMake package: find_package(skygvins) then target_link_libraries(x skygvins::client).
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# Not skygvins_add_library: installed targets need build/install include interfaces.
add_library(skygvins_api STATIC api_json.cc)
add_library(skygvins::api ALIAS skygvins_api)
set_target_properties(skygvins_api PROPERTIES EXPORT_NAME api)
target_include_directories(skygvins_api PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(skygvins_api PUBLIC nlohmann_json::nlohmann_json)
skygvins_target_options(skygvins_api)

add_library(skygvins_client STATIC client.cc)
add_library(skygvins::client ALIAS skygvins_client)
set_target_properties(skygvins_client PROPERTIES EXPORT_NAME client)
target_include_directories(skygvins_client PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(skygvins_client PUBLIC skygvins_api PRIVATE PkgConfig::CPPHTTPLIB Threads::Threads)
find_package(Threads REQUIRED)
skygvins_target_options(skygvins_client)

add_executable(skygvins-cli cli_main.cc)
target_link_libraries(skygvins-cli PRIVATE skygvins_client nlohmann_json::nlohmann_json)
skygvins_target_options(skygvins-cli)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS skygvins_api skygvins_client EXPORT skygvinsTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS skygvins-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES api_types.h api_json.h client.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/client_sdk)
install(FILES python/skygvins_client.py DESTINATION ${CMAKE_INSTALL_DATADIR}/skygvins/python)
install(EXPORT skygvinsTargets NAMESPACE skygvins:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skygvins)
configure_package_config_file(skygvinsConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/skygvinsConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skygvins)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/skygvinsConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/skygvinsConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/skygvinsConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skygvins)
