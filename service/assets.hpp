#pragma once
// The files the service serves as they are: the page (service/page/) and the OpenAPI
// document (service/openapi.json), compiled into the binary (service/CMakeLists.txt embeds
// them), so the page works offline and from any working directory.
#include <string_view>
#include <vector>

namespace elbow::service {

struct Asset {
  std::string_view path;  // URL path: "/", "/app.js", "/openapi.json"
  std::string_view content_type;
  std::string_view body;
};

const std::vector<Asset>& assets();  // generated: build/service/assets.cpp

}  // namespace elbow::service
