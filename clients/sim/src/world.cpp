#include "tseasl/sim/world.hpp"

#include "tseasl/core/forest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tseasl::sim {

World::World(CostMap truth, double sensor_range, SensorNoise noise)
    : truth_(std::move(truth)),
      truth_ptr_(std::make_shared<const CostMap>(truth_)),
      known_(truth_.info(), cost::kUnknown),
      truth_distance_(truth_, UnknownCellPolicy{}),
      range_(sensor_range),
      noise_(noise) {
  if (truth_.hasElevation()) {
    known_.setElevation(std::vector<float>(truth_.cells().size(), std::numeric_limits<float>::quiet_NaN()));
  }
}

Attitude World::attitude(const RobotModel& robot, const Pose2& pose) const {
  return attitudeAt(truth_, pose, robot);
}

std::optional<MapPatch> World::observe(const Vec2& at) {
  const CellIndex c = known_.worldToCell(at.x(), at.y());
  const int r = static_cast<int>(std::ceil(range_ / known_.resolution()));
  const double r2 = (range_ / known_.resolution()) * (range_ / known_.resolution());
  int lo_i = known_.width(), lo_j = known_.height(), hi_i = -1, hi_j = -1;
  const std::uint64_t observation = ++observations_;
  const auto measured = [&](int i, int j) -> std::uint8_t {
    const std::uint8_t v = truth_.at(i, j);
    if (!(noise_.terrain_sd > 0.0) || v >= cost::kInscribed) return v;
    // One draw per cell and observation, whatever the order or number of rays reaching the cell.
    const auto cell = static_cast<std::uint64_t>(j) * static_cast<std::uint64_t>(truth_.width()) +
                      static_cast<std::uint64_t>(i);
    SeededRandom random(noise_.seed ^ (observation * 0x9E3779B97F4A7C15ULL) ^ (cell * 0xC2B2AE3D27D4EB4FULL));
    const double noisy = std::clamp(std::round(v + noise_.terrain_sd * random.gaussian()), 0.0,
                                    static_cast<double>(cost::kInscribed - 1));
    return static_cast<std::uint8_t>(noisy);
  };
  const bool ground = truth_.hasElevation();
  const auto reveal = [&](int i, int j) {
    const std::uint8_t v = measured(i, j);
    // The ground is seen once and for all (the sensor measures it exactly).
    bool seen_ground = false;
    if (ground) {
      float& z = known_.mutableElevation()[known_.index(i, j)];
      const float truth = truth_.elevationAtCell(i, j);
      seen_ground = std::isnan(z) && !std::isnan(truth);
      if (seen_ground) z = truth;
    }
    if (known_.at(i, j) != v || seen_ground) {
      known_.set(i, j, v);
      lo_i = std::min(lo_i, i);
      lo_j = std::min(lo_j, j);
      hi_i = std::max(hi_i, i);
      hi_j = std::max(hi_j, j);
    }
  };
  // A ray (Bresenham) to every cell on the boundary of the square around the sensor covers every
  // cell of the disc; each ray stops at the range or at the first lethal cell.
  const auto cast = [&](int ti, int tj) {
    int x = c.i, y = c.j;
    const int dx = std::abs(ti - c.i), dy = -std::abs(tj - c.j);
    const int sx = c.i < ti ? 1 : -1, sy = c.j < tj ? 1 : -1;
    int err = dx + dy;
    for (;;) {
      const double d2 = static_cast<double>((x - c.i) * (x - c.i) + (y - c.j) * (y - c.j));
      if (d2 > r2 || !known_.inBounds(x, y)) return;
      reveal(x, y);
      if (truth_.at(x, y) >= cost::kInscribed && truth_.at(x, y) != cost::kUnknown) return;
      if (x == ti && y == tj) return;
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        x += sx;
      }
      if (e2 <= dx) {
        err += dx;
        y += sy;
      }
    }
  };
  for (int k = -r; k <= r; ++k) {
    cast(c.i + k, c.j - r);
    cast(c.i + k, c.j + r);
    cast(c.i - r, c.j + k);
    cast(c.i + r, c.j + k);
  }
  if (hi_i < 0) return std::nullopt;
  return known_.extractPatch(lo_i, lo_j, hi_i - lo_i + 1, hi_j - lo_j + 1);
}

namespace {

/// Points on the footprint's outline, every ~0.1 m.
std::vector<Vec2> outline(const RobotModel& robot, const Pose2& pose) {
  std::vector<Vec2> out;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const auto& fp = robot.footprint;
  for (std::size_t k = 0; k < fp.size(); ++k) {
    const Vec2 a = fp[k], b = fp[(k + 1) % fp.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
    for (int m = 0; m < n; ++m) {
      const Vec2 p = a + (b - a) * (static_cast<double>(m) / n);
      out.emplace_back(pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y());
    }
  }
  return out;
}

}  // namespace

bool World::collides(const RobotModel& robot, const Pose2& pose) const {
  if (!checker_ || checker_->robot().footprint != robot.footprint) {
    checker_ = std::make_shared<CollisionChecker>(truth_ptr_, robot, UnknownCellPolicy{});
  }
  return checker_->inCollision(pose);
}

double World::clearance(const RobotModel& robot, const Pose2& pose) const {
  if (collides(robot, pose)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& p : outline(robot, pose)) {
    const CellIndex c = truth_.worldToCell(p.x(), p.y());
    if (!truth_.inBounds(c.i, c.j)) continue;
    // The distance field is measured between cell centres: take off half a cell's diagonal.
    best = std::min(best, static_cast<double>(truth_distance_.at(c.i, c.j)) - 0.7071 * truth_.resolution());
  }
  return std::max(0.0, best);
}

}  // namespace tseasl::sim
