#pragma once
// Cost maps from the Warthog's occupancy grids, and trajectories to ROS path points. Throws
// tseasl::Error naming the field for what the service cannot take (a rotated grid origin,
// values outside -1..100, an update outside its grid).

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/trajectory.hpp"
#include "tseasl/warthog/ros_io.hpp"

#include <functional>
#include <optional>

namespace tseasl::warthog {

/// OccupancyGrid value -> costmap_2d cost: -1 unknown (255), 0 free, 100 lethal (254),
/// 99 inscribed (253), 1-98 scaled onto 1-252.
[[nodiscard]] std::uint8_t occupancyToCost(std::int8_t value);
/// The whole grid with its origin, resolution and frame (a rolling window moves with each one).
[[nodiscard]] CostMap fromGrid(const GridData& grid);
/// An update of the grid `info` (the last whole grid) as a patch of it.
[[nodiscard]] MapPatch fromGridUpdate(const GridUpdateData& update, const GridInfo& info);
/// The elevation image of the grid `info`: sensor_msgs/Image, encoding 32FC1 (metres, NaN
/// unknown), the grid's width and height, its rows in the grid's order (row 0 the lowest y, as
/// OccupancyGrid.data). Known values must be finite within +-20000 m.
[[nodiscard]] std::vector<float> elevationFromImage(const ImageData& image, const GridInfo& info);
[[nodiscard]] std::vector<PathPoint> toPathPoints(const Trajectory& t);

}  // namespace tseasl::warthog

namespace tseasl::warthog {

/// The regional map the adapter plans in: the robot's local cost map is a rolling window a few
/// tens of metres wide, but a goal lies farther away. The adapter keeps a map in the odometry
/// frame covering the robot, the goal and every window seen (unknown where nothing was seen, as
/// the planner expects) and pastes each window into it; what changed goes to the server as a
/// patch, and the whole map only when the region has to grow.
class RegionalMap {
 public:
  explicit RegionalMap(double margin_m = 15.0) : margin_(margin_m) {}
  /// Makes the region cover `points` and the window `local` (same frame and resolution, its
  /// origin on the region's cell lattice). True when the map was created or grown: send it whole.
  bool cover(const std::vector<Vec2>& points, const GridInfo& local);
  /// Writes the known cells of a window into the region; the block that changed, if any.
  std::optional<MapPatch> paste(const CostMap& local);
  /// Writes an update of the window `local` into the region.
  std::optional<MapPatch> pastePatch(const GridInfo& local, const MapPatch& patch);
  /// Writes the window's elevation (one value per cell of `local`) into the region's (NaN cells
  /// leave what was known).
  std::optional<MapPatch> pasteElevation(const GridInfo& local, const std::vector<float>& z);
  [[nodiscard]] const std::optional<CostMap>& map() const { return map_; }

 private:
  /// Writes cells (`value`, unknown ones skipped) and/or elevation (`z`, NaN skipped) of the
  /// block (x0, y0, w, h) of window `local`; either may be empty.
  std::optional<MapPatch> write(const GridInfo& local, int x0, int y0, int w, int h,
                                const std::function<std::uint8_t(int, int)>& value,
                                const std::function<float(int, int)>& z = {});
  double margin_;
  std::optional<CostMap> map_;
};

}  // namespace tseasl::warthog
