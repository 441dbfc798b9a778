# The lookup service `elbow serve`: HTTP transport (cpp-httplib, in http.cpp only), request
# fields, table set with hot reload, live FE pool, endpoints, and the embedded page.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

set(asset_sources page/index.html page/app.js openapi.json)
list(TRANSFORM asset_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/assets.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake ${asset_sources}
  COMMENT "Embedding the service page and openapi.json")

add_library(elbow_service STATIC http.cpp query_fields.cpp body_reader.cpp table_set.cpp live_pool.cpp lookup_service.cpp
                                 ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp)
target_link_libraries(elbow_service PUBLIC elbow_frontend Threads::Threads PRIVATE PkgConfig::HTTPLIB)
