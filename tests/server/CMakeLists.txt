# Server unit tests (one executable: each links Fast DDS, so fewer links build faster).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(nlohmann_json REQUIRED)
skygvins_add_test(server_unit_test
  SOURCES config_test.cc validate_test.cc reorder_buffer_test.cc stream_watermark_test.cc auth_test.cc http_api_test.cc
  DEPS skygvins::server_core PkgConfig::CPPHTTPLIB nlohmann_json::nlohmann_json
  LABELS server TIMEOUT 60)
