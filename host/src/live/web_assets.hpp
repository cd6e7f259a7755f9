#pragma once
// The viewer page's files, embedded at build time (cmake/embed_assets.cmake): the project's
// index.html and viewer.js (host/web/), three.js and its OrbitControls from Debian's libjs-three.
#include <string_view>

namespace thermomap::host {

struct WebAsset {
  const char* path;  // as requested: "/", "/viewer.js", ...
  const char* contentType;
  std::string_view bytes;
};

// The asset served at exactly this path; null for any other (C++17: the server's unit is).
const WebAsset* findWebAsset(std::string_view path);

}  // namespace thermomap::host
