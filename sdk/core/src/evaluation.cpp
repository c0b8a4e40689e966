#include "tseasl/core/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tseasl {

CollisionChecker::CollisionChecker(std::shared_ptr<const CostMap> map, const RobotModel& robot,
                                   UnknownCellPolicy policy)
    : map_(std::move(map)), robot_(robot), policy_(policy), distance_(*map_, policy) {
  const double r = map_->resolution();
  // Distances are measured between cell centres; a pose is anywhere inside its cell.
  surely_free_ = robot_.circumscribedRadius() + std::numbers::sqrt2 * r;
  surely_colliding_ = robot_.inscribedRadius() - std::numbers::sqrt2 * 0.5 * r;
}

bool CollisionChecker::inCollision(const Pose2& pose) const {
  const CellIndex c = map_->worldToCell(pose.x, pose.y);
  if (!map_->inBounds(c.i, c.j)) return true;
  const double d = distance_.at(c.i, c.j);
  if (d < surely_colliding_) return true;
  const double rc = robot_.circumscribedRadius() + std::numbers::sqrt2 * map_->resolution();
  const bool near_edge = c.i * map_->resolution() < rc || c.j * map_->resolution() < rc ||
                         (map_->width() - 1 - c.i) * map_->resolution() < rc ||
                         (map_->height() - 1 - c.j) * map_->resolution() < rc;
  if (d >= surely_free_ && !near_edge) return false;
  const Vec2 centre = map_->cellCenter(c.i, c.j);
  for (const auto& off : footprintCells(
           robot_.footprint, {pose.x - centre.x(), pose.y - centre.y(), pose.yaw}, map_->resolution())) {
    const int i = c.i + off.i;
    const int j = c.j + off.j;
    if (!map_->inBounds(i, j) || blocking(i, j)) return true;
  }
  return false;
}

double applyVelocityProfile(Trajectory& traj, const std::vector<double>& caps, double v_start, double v_end,
                            double accel, double decel) {
  auto& pts = traj.points;
  const std::size_t n = pts.size();
  if (n == 0) return 0.0;
  std::vector<double> v(n);
  v[0] = std::min(std::max(v_start, 0.0), caps[0]);
  for (std::size_t k = 1; k < n; ++k) {
    const double ds = std::max(0.0, pts[k].s - pts[k - 1].s);
    v[k] = std::min(caps[k], std::sqrt(v[k - 1] * v[k - 1] + 2.0 * accel * ds));
  }
  v[n - 1] = std::min(v[n - 1], std::max(v_end, 0.0));
  for (std::size_t k = n - 1; k-- > 0;) {
    const double ds = std::max(0.0, pts[k + 1].s - pts[k].s);
    v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0 * decel * ds));
  }
  double t = 0.0;
  pts[0].v = v[0];
  pts[0].t = 0.0;
  for (std::size_t k = 1; k < n; ++k) {
    const double ds = std::max(0.0, pts[k].s - pts[k - 1].s);
    const double mean = v[k] + v[k - 1];
    if (ds > 0.0) t += mean > 0.0 ? 2.0 * ds / mean : std::numeric_limits<double>::infinity();
    pts[k].v = v[k];
    pts[k].t = t;
  }
  return t;
}

std::vector<double> speedCaps(const Trajectory& traj, const CollisionChecker& checker) {
  std::vector<double> caps;
  caps.reserve(traj.size());
  const auto& map = checker.map();
  for (const auto& p : traj.points) {
    double cap = checker.robot().curvatureSpeedCap(p.kappa);
    const CellIndex c = map.worldToCell(p.x, p.y);
    cap = map.inBounds(c.i, c.j)
              ? std::min(cap, checker.robot().terrainSpeed(map.at(c.i, c.j), checker.policy()))
              : 0.0;
    caps.push_back(cap);
  }
  return caps;
}

PathEvaluation evaluatePath(const Trajectory& path, double start_speed, const CollisionChecker& checker,
                            double max_sample_step) {
  PathEvaluation out;
  bool dense = true;
  for (std::size_t k = 1; k < path.size() && dense; ++k) {
    dense = path.points[k].s - path.points[k - 1].s <= max_sample_step + 1e-9;
  }
  out.trajectory = dense ? path : path.resampled(max_sample_step);
  for (std::size_t k = 0; k < out.trajectory.size(); ++k) {
    if (checker.inCollision(out.trajectory.points[k].pose())) {
      out.collision_free = false;
      out.first_collision = static_cast<int>(k);
      break;
    }
  }
  const auto& robot = checker.robot();
  out.duration = applyVelocityProfile(out.trajectory, speedCaps(out.trajectory, checker), start_speed, 0.0,
                                      robot.max_accel, robot.max_decel);
  return out;
}

}  // namespace tseasl
