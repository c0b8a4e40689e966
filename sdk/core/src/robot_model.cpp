#include "tseasl/core/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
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
  if (out.str().empty() && !(footprint_padding >= 0.0 && footprint_padding <= 1.0)) {
    out << "footprint_padding must be between 0 and 1 m, got " << footprint_padding;
  }
  if (out.str().empty() && min_terrain_speed > max_speed) {
    out << "min_terrain_speed (" << min_terrain_speed << ") must not exceed max_speed (" << max_speed << ")";
  }
  positive(max_yaw_accel, "max_yaw_accel");
  if (out.str().empty() && reverse.enabled &&
      !(std::isfinite(reverse.max_speed) && reverse.max_speed > 0.0 && reverse.max_speed <= max_speed)) {
    out << "reverse.max_speed must be in (0, max_speed = " << max_speed << "], got " << reverse.max_speed;
  }
  // Below 1, reverse time would cost less than the time heuristic assumes (it would no longer be
  // admissible) and reverse would win over forward at equal time.
  if (out.str().empty() && reverse.enabled &&
      !(std::isfinite(reverse.cost_factor) && reverse.cost_factor >= 1.0 && reverse.cost_factor <= 100.0)) {
    out << "reverse.cost_factor must be in [1, 100], got " << reverse.cost_factor;
  }
  positive(terrain.wheelbase, "terrain.wheelbase");
  positive(terrain.track, "terrain.track");
  constexpr double kRightAngle = 1.5707963267948966;
  if (out.str().empty() && !(terrain.max_roll > 0.0 && terrain.max_roll < kRightAngle)) {
    out << "terrain.max_roll must be between 0 and 90 degrees, got " << toDegrees(terrain.max_roll);
  }
  if (out.str().empty() && !(terrain.max_pitch > 0.0 && terrain.max_pitch < kRightAngle)) {
    out << "terrain.max_pitch must be between 0 and 90 degrees, got " << toDegrees(terrain.max_pitch);
  }
  positive(terrain.traction, "terrain.traction");
  if (out.str().empty() && !(terrain.speed_knee >= 0.0 && terrain.speed_knee < 1.0)) {
    out << "terrain.speed_knee must be in [0, 1), got " << terrain.speed_knee;
  }
  positive(terrain.min_speed, "terrain.min_speed");
  if (out.str().empty() && terrain.min_speed > max_speed) {
    out << "terrain.min_speed (" << terrain.min_speed << ") must not exceed max_speed (" << max_speed << ")";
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

double RobotModel::turnInPlaceDuration(double angle) const {
  const double a = std::abs(angle);
  const double ramp = max_yaw_rate * max_yaw_rate / max_yaw_accel;  // angle turned reaching the rate and back
  if (a <= ramp) return 2.0 * std::sqrt(a / max_yaw_accel);
  return 2.0 * max_yaw_rate / max_yaw_accel + (a - ramp) / max_yaw_rate;
}

RobotModel::TurnSample RobotModel::turnInPlaceAt(double total, double turned) const {
  const double a = std::abs(total);
  const double x = std::clamp(std::abs(turned), 0.0, a);
  const double duration = turnInPlaceDuration(a);
  // The peak rate and the angle of each ramp: the rate is reached, or the turn is a triangle.
  const double peak = std::min(max_yaw_rate, std::sqrt(a * max_yaw_accel));
  const double ramp = 0.5 * peak * peak / max_yaw_accel;
  if (x <= ramp) {
    const double t = std::sqrt(2.0 * x / max_yaw_accel);
    return {t, max_yaw_accel * t};
  }
  if (x >= a - ramp) {
    const double left = std::sqrt(2.0 * (a - x) / max_yaw_accel);
    return {duration - left, max_yaw_accel * left};
  }
  return {peak / max_yaw_accel + (x - ramp) / peak, peak};
}

std::vector<Vec2> RobotModel::bodyFootprint() const {
  return footprint_padding > 0.0 ? offsetConvexPolygon(footprint, -footprint_padding) : footprint;
}

void RobotModel::padFootprint(double padding) {
  footprint = offsetConvexPolygon(footprint, padding);
  footprint_padding += padding;
}

std::vector<Vec2> offsetConvexPolygon(const std::vector<Vec2>& polygon, double distance) {
  const std::size_t n = polygon.size();
  if (n < 3 || distance == 0.0) return polygon;
  double area2 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = polygon[k];
    const Vec2& b = polygon[(k + 1) % n];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  const double outward = area2 > 0.0 ? 1.0 : -1.0;  // counter-clockwise: the right-hand normal
  // Edge k's line moved along its outward normal; vertex k joins the lines of edges k-1 and k.
  std::vector<Vec2> point(n), dir(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 d = (polygon[(k + 1) % n] - polygon[k]).normalized();
    dir[k] = d;
    point[k] = polygon[k] + outward * distance * Vec2(d.y(), -d.x());
  }
  std::vector<Vec2> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t prev = (k + n - 1) % n;
    const Vec2& d0 = dir[prev];
    const Vec2& d1 = dir[k];
    const double cross = d0.x() * d1.y() - d0.y() * d1.x();
    if (std::abs(cross) < 1e-12) {
      out[k] = point[k];  // collinear edges: the shifted vertex
      continue;
    }
    const Vec2 w = point[k] - point[prev];
    const double t = (w.x() * d1.y() - w.y() * d1.x()) / cross;
    out[k] = point[prev] + t * d0;
  }
  return out;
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
  // Collect into a small grid over the footprint's bounding box: sorted and without repeats.
  const double reach = [&] {
    double r = 0.0;
    for (const auto& p : footprint) r = std::max(r, p.norm());
    return r;
  }();
  const int i0 = static_cast<int>(std::floor((pose.x - reach) / resolution + 0.5)) - 1;
  const int j0 = static_cast<int>(std::floor((pose.y - reach) / resolution + 0.5)) - 1;
  const int w = static_cast<int>(std::ceil(2.0 * reach / resolution)) + 4;
  std::vector<std::uint8_t> mark(static_cast<std::size_t>(w) * static_cast<std::size_t>(w), 0);
  visitFootprintCells(footprint, pose, resolution, [&](int i, int j) {
    mark[static_cast<std::size_t>(j - j0) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i - i0)] =
        1;
    return false;
  });
  std::vector<CellIndex> out;
  for (int j = 0; j < w; ++j) {
    for (int i = 0; i < w; ++i) {
      if (mark[static_cast<std::size_t>(j) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i)] !=
          0) {
        out.push_back({i + i0, j + j0});
      }
    }
  }
  return out;
}

}  // namespace tseasl
