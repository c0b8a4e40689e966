#pragma once
// Reading cost maps from files: ROS map_server maps (YAML + PGM/PNG) and Moving AI grid maps and
// scenarios. Every loader throws tseasl::Error with a message naming the file and what is wrong.

#include "tseasl/core/costmap.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace tseasl {

/// map_server's interpretation modes of the image.
enum class MapMode { kTrinary, kScale, kRaw };

/// The parsed map_server YAML.
struct RosMapMetadata {
  std::filesystem::path image;  ///< absolute, resolved against the YAML's folder
  double resolution = 0.0;
  double origin_x = 0.0;
  double origin_y = 0.0;
  double origin_yaw = 0.0;  ///< read but not applied, as costmap_2d does
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::kTrinary;
};

/// Converts an OccupancyGrid value (-1 unknown, 0 free, 1-98 cost, 99 inscribed, 100 lethal) to
/// a costmap_2d cell value. Values outside [-1, 100] are treated as unknown.
[[nodiscard]] std::uint8_t occupancyToCost(int occupancy);
/// The inverse of occupancyToCost (costmap_2d's cost translation table).
[[nodiscard]] int costToOccupancy(std::uint8_t cost);

[[nodiscard]] RosMapMetadata readRosMapYaml(const std::filesystem::path& yaml_path);
/// Loads a ROS map_server map. The image's top row becomes the map's highest row.
[[nodiscard]] CostMap loadRosMap(const std::filesystem::path& yaml_path);
/// Writes a map as map_server YAML + PGM in raw mode (pixel = OccupancyGrid value, 255 unknown).
/// Returns the image path written.
std::filesystem::path saveRosMap(const CostMap& map, const std::filesystem::path& yaml_path);

/// A Moving AI grid map: `.` `G` `S` passable (free), `@` `O` `T` `W` blocked (lethal). The
/// resolution is 1 m and the origin (0, 0); Moving AI cell (x, y) (row y counted from the top) is
/// map cell (x, height - 1 - y), see movingAiToCell.
[[nodiscard]] CostMap loadMovingAiMap(const std::filesystem::path& path);
[[nodiscard]] inline CellIndex movingAiToCell(const CostMap& map, int x, int y) {
  return {x, map.height() - 1 - y};
}

/// One line of a Moving AI `.scen` file.
struct MovingAiQuery {
  int bucket = 0;
  std::string map_name;
  int map_width = 0;
  int map_height = 0;
  int start_x = 0;
  int start_y = 0;
  int goal_x = 0;
  int goal_y = 0;
  double optimal_length = 0.0;  ///< 0 with start != goal means unreachable

  [[nodiscard]] bool expectsUnreachable() const {
    return optimal_length == 0.0 && (start_x != goal_x || start_y != goal_y);
  }
};
[[nodiscard]] std::vector<MovingAiQuery> loadMovingAiScenario(const std::filesystem::path& path);

/// Loads a map by its file name: `.yaml` as a ROS map, `.map` as a Moving AI map.
[[nodiscard]] CostMap loadMap(const std::filesystem::path& path);

}  // namespace tseasl
