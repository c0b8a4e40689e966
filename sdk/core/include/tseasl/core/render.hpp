#pragma once
// Pictures in the paper's style: lethal cells black, inflated cells (within the inscribed radius
// of an obstacle) gray, free white, costs shaded, unknown tinted; trajectories, footprints, and
// the search's closed (blue) and open (red) nodes.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/trajectory.hpp"

#include <array>
#include <filesystem>
#include <memory>
#include <vector>

namespace tseasl {

struct Rgb {
  std::uint8_t r, g, b;
};

namespace colors {
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kGreen{0, 170, 0};
inline constexpr Rgb kBlue{40, 80, 230};
inline constexpr Rgb kRed{220, 30, 30};
inline constexpr Rgb kOrange{240, 140, 0};
}  // namespace colors

/// A raster canvas over a cost map, one or more pixels per cell. Opaque so the header does not
/// pull in OpenCV.
class MapCanvas {
 public:
  /// Draws the map: lethal black, cells closer than `inflation_radius` (m) to lethal gray,
  /// traversal costs shaded from white, unknown light blue-gray.
  MapCanvas(const CostMap& map, double inflation_radius, int pixels_per_cell = 1);
  ~MapCanvas();
  MapCanvas(const MapCanvas&) = delete;
  MapCanvas& operator=(const MapCanvas&) = delete;

  void drawPoints(const std::vector<Vec2>& points, Rgb color, int radius_px = 1);
  /// Forward stretches solid, reverse stretches dashed, a ring where the robot turns in place.
  void drawTrajectory(const Trajectory& traj, Rgb color, int thickness_px = 2);
  void drawPolygon(const std::vector<Vec2>& polygon, Rgb color, int thickness_px = 1);
  void drawCircle(const Vec2& centre, double radius_m, Rgb color, int thickness_px = 1);
  void drawText(const std::string& text, int x_px, int y_px, Rgb color, double scale = 0.5);
  [[nodiscard]] int widthPx() const;
  [[nodiscard]] int heightPx() const;
  /// Writes a PNG (Error if it cannot).
  void save(const std::filesystem::path& png) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tseasl
