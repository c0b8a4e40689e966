#pragma once
// Helpers shared by the test suites: where the external data, plugins and binaries are, small
// map builders, and running a command to capture its output.

#include "tseasl/core/costmap.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace tseasl::test {

inline std::filesystem::path sharedData(const std::string& rel) {
  return std::filesystem::path(TSEASL_SHARED_DATA_DIR) / rel;
}
inline std::filesystem::path pluginDir() {
  return TSEASL_PLUGIN_DIR;
}
inline std::filesystem::path testPluginDir() {
  return TSEASL_TEST_PLUGIN_DIR;
}
inline std::filesystem::path sourceDir() {
  return TSEASL_SOURCE_DIR;
}
inline std::filesystem::path binary(const std::string& name) {
  return std::filesystem::path(TSEASL_BIN_DIR) / name;
}

/// An empty (free) map of w x h cells.
inline CostMap emptyMap(int w, int h, double resolution, double ox = 0.0, double oy = 0.0) {
  GridInfo info;
  info.resolution = resolution;
  info.width = w;
  info.height = h;
  info.origin_x = ox;
  info.origin_y = oy;
  return CostMap(info, cost::kFree);
}

/// Sets every cell whose centre lies in the axis-aligned box [x0, x1] x [y0, y1] (metres).
inline void fillBox(CostMap& map, double x0, double y0, double x1, double y1, std::uint8_t value) {
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const auto c = map.cellCenter(i, j);
      if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) map.set(i, j, value);
    }
  }
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs a shell command, capturing its combined output.
inline CommandResult run(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) r.output += buf.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string lastLine(const std::string& text) {
  auto end = text.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  auto start = text.rfind('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1,
                     end - (start == std::string::npos ? 0 : start + 1) + 1);
}

}  // namespace tseasl::test
