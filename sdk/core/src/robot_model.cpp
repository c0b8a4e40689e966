#include "tseasl/core/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace tseasl {

RobotModel RobotModel::warthog() {
  RobotModel m;
  m.name = "warthog";
  m.footprint = {{0.76, 0.69}, {0.76, -0.69}, {-0.76, -0.69}, {-0.76, 0.69}};
  return m;
}

std::string RobotModel::validate() const {
  std::ostringstream out;
  auto positive = [&](double v, const char* field) {
    if (out.str().empty() && !(std::isfinite(v) && v > 0.0)) {
      out << field << " must be a positive number, got " << v;
    }
  };
  if (footprint.size() < 3) out << "footprint needs at least 3 points, got " << footprint.size();
  for (const auto& p : footprint) {
    if (out.str().empty() && !(std::isfinite(p.x()) && std::isfinite(p.y()))) {
      out << "footprint has a non-finite point";
    }
  }
  positive(max_speed, "max_speed");
  positive(max_accel, "max_accel");
  positive(max_decel, "max_decel");
  positive(max_lateral_accel, "max_lateral_accel");
  positive(min_turning_radius, "min_turning_radius");
  positive(max_yaw_rate, "max_yaw_rate");
  positive(min_terrain_speed, "min_terrain_speed");
  if (out.str().empty() && min_terrain_speed > max_speed) {
    out << "min_terrain_speed (" << min_terrain_speed << ") must not exceed max_speed (" << max_speed << ")";
  }
  if (out.str().empty() && !pointInPolygon(footprint, Vec2::Zero())) {
    out << "footprint must contain the robot's origin (0, 0)";
  }
  return out.str();
}

double RobotModel::inscribedRadius() const {
  double r = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < footprint.size(); ++k) {
    const Vec2 a = footprint[k];
    const Vec2 b = footprint[(k + 1) % footprint.size()];
    const Vec2 ab = b - a;
    const double t = std::clamp(-a.dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    r = std::min(r, (a + t * ab).norm());
  }
  return footprint.empty() ? 0.0 : r;
}

double RobotModel::circumscribedRadius() const {
  double r = 0.0;
  for (const auto& p : footprint) r = std::max(r, p.norm());
  return r;
}

double RobotModel::terrainSpeed(std::uint8_t cell, const UnknownCellPolicy& policy) const {
  const std::uint8_t v = policy.effective(cell);
  if (v == cost::kLethal) return 0.0;
  if (v >= cost::kInscribed) return min_terrain_speed;
  const double t = v / static_cast<double>(cost::kMaxTraversable);
  return max_speed + t * (min_terrain_speed - max_speed);
}

std::array<double, 256> RobotModel::terrainSpeedTable(const UnknownCellPolicy& policy) const {
  std::array<double, 256> table{};
  for (int c = 0; c < 256; ++c)
    table[static_cast<std::size_t>(c)] = terrainSpeed(static_cast<std::uint8_t>(c), policy);
  return table;
}

double RobotModel::curvatureSpeedCap(double kappa) const {
  const double k = std::abs(kappa);
  if (k < 1e-9) return max_speed;
  return std::min(max_speed, std::sqrt(max_lateral_accel / k));
}

bool pointInPolygon(const std::vector<Vec2>& polygon, const Vec2& p) {
  // Winding-independent test for convex polygons: p is on one side of every edge.
  int sign = 0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Vec2 a = polygon[k];
    const Vec2 b = polygon[(k + 1) % polygon.size()];
    const double cross = (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
    if (std::abs(cross) < 1e-12) continue;
    const int s = cross > 0 ? 1 : -1;
    if (sign == 0) {
      sign = s;
    } else if (s != sign) {
      return false;
    }
  }
  return true;
}

std::vector<CellIndex> footprintCells(const std::vector<Vec2>& footprint, const Pose2& pose,
                                      double resolution) {
  const double c = std::cos(pose.yaw);
  const double s = std::sin(pose.yaw);
  std::vector<Vec2> world;
  world.reserve(footprint.size());
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = min_x;
  double max_x = -min_x;
  double max_y = -min_x;
  for (const auto& p : footprint) {
    const Vec2 w{pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y()};
    world.push_back(w);
    min_x = std::min(min_x, w.x());
    min_y = std::min(min_y, w.y());
    max_x = std::max(max_x, w.x());
    max_y = std::max(max_y, w.y());
  }
  auto toCell = [resolution](double v) { return static_cast<int>(std::floor(v / resolution + 0.5)); };
  // A flat grid over the bounding box (one cell of margin for the outline's rounding).
  const int i0 = toCell(min_x) - 1;
  const int j0 = toCell(min_y) - 1;
  const int w = toCell(max_x) - i0 + 2;
  const int h = toCell(max_y) - j0 + 2;
  std::vector<std::uint8_t> mark(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  auto at = [&](int i, int j) -> std::uint8_t& {
    return mark[static_cast<std::size_t>(j - j0) * static_cast<std::size_t>(w) +
                static_cast<std::size_t>(i - i0)];
  };
  // Interior: cells whose centre is inside, row by row (the convex polygon cuts each row of cell
  // centres in one interval).
  for (int j = j0; j < j0 + h; ++j) {
    const double y = j * resolution;
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (std::size_t k = 0; k < world.size(); ++k) {
      const Vec2 a = world[k];
      const Vec2 b = world[(k + 1) % world.size()];
      if ((a.y() - y) * (b.y() - y) > 0.0 || a.y() == b.y()) continue;
      const double x = a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (lo > hi) continue;
    const int ilo = std::max(i0, static_cast<int>(std::ceil(lo / resolution - 1e-9)));
    const int ihi = std::min(i0 + w - 1, static_cast<int>(std::floor(hi / resolution + 1e-9)));
    for (int i = ilo; i <= ihi; ++i) at(i, j) = 1;
  }
  // The outline, sampled finer than a cell, so thin footprints and edges are never missed.
  for (std::size_t k = 0; k < world.size(); ++k) {
    const Vec2 a = world[k];
    const Vec2 b = world[(k + 1) % world.size()];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (resolution * 0.25))));
    for (int t = 0; t <= steps; ++t) {
      const Vec2 p = a + (b - a) * (static_cast<double>(t) / steps);
      at(toCell(p.x()), toCell(p.y())) = 1;
    }
  }
  std::vector<CellIndex> out;
  for (int j = j0; j < j0 + h; ++j) {
    for (int i = i0; i < i0 + w; ++i) {
      if (at(i, j) != 0) out.push_back({i, j});
    }
  }
  return out;
}

}  // namespace tseasl
