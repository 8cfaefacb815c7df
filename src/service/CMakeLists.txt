# The reasoning service (server.h): HTTP/JSON over the knowledge base, the
# plausibility filter and the localizer, on cpp-httplib (Debian's
# libcpp-httplib-dev is a compiled library: its pkg-config flags select the
# build's TLS/compression options, which must match the header).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

semloc_library(service
  SOURCES request.cc metrics.cc localizer_session.cc shared_knowledge_base.cc server.cc
  DEPS semloc_common semloc_rules semloc_map semloc_log semloc_filter semloc_localize
       semloc_contextmap semloc_plan
       PkgConfig::HTTPLIB Threads::Threads nlohmann_json::nlohmann_json)
target_compile_definitions(semloc_service PRIVATE SEMLOC_VERSION="${PROJECT_VERSION}")

semloc_test(semloc_service_test
  SOURCES request_test.cc metrics_test.cc localizer_session_test.cc server_test.cc
          service_test_support.cc serve_cli_test.cc
  DEPS semloc_service semloc_test_support semloc_kb SQLite::SQLite3)

# Load generator for tools/service/load_test.sh (not a test: a measurement).
add_executable(semloc_service_load ${PROJECT_SOURCE_DIR}/tools/service/load_client.cc)
target_link_libraries(semloc_service_load PRIVATE PkgConfig::HTTPLIB Threads::Threads
                      nlohmann_json::nlohmann_json)
