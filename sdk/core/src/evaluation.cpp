#include "tseasl/core/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tseasl {

CollisionChecker::CollisionChecker(std::shared_ptr<const CostMap> map, const RobotModel& robot,
                                   UnknownCellPolicy policy)
    : map_(std::move(map)), robot_(robot), policy_(policy), distance_(*map_, policy), body_(robot.bodyFootprint()) {
  const double r = map_->resolution();
  // Distances are measured between cell centres; a pose is anywhere inside its cell.
  surely_free_ = robot_.circumscribedRadius() + std::numbers::sqrt2 * r;
  surely_colliding_ = robot_.inscribedRadius() - std::numbers::sqrt2 * 0.5 * r;
  RobotModel body = robot_;
  body.footprint = body_;
  body_surely_free_ = body.circumscribedRadius() + std::numbers::sqrt2 * r;
  body_surely_colliding_ = body.inscribedRadius() - std::numbers::sqrt2 * 0.5 * r;
  cover_ = coverOf(robot_.footprint);
  body_cover_ = coverOf(body_);
}

CollisionChecker::Cover CollisionChecker::coverOf(const std::vector<Vec2>& polygon) {
  // Split the bounding box along its longer side into near-square pieces, one circle each.
  Cover cover;
  if (polygon.empty()) return cover;
  double x0 = polygon.front().x(), x1 = x0, y0 = polygon.front().y(), y1 = y0;
  for (const auto& p : polygon) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  const bool along_x = x1 - x0 >= y1 - y0;
  const double length = along_x ? x1 - x0 : y1 - y0;
  const double width = along_x ? y1 - y0 : x1 - x0;
  const int pieces = std::clamp(static_cast<int>(std::ceil(length / std::max(width, 1e-6))), 1, 4);
  const double piece = length / pieces;
  cover.radius = std::hypot(0.5 * piece, 0.5 * width);
  for (int k = 0; k < pieces; ++k) {
    const double along = (along_x ? x0 : y0) + (k + 0.5) * piece;
    const double across = along_x ? 0.5 * (y0 + y1) : 0.5 * (x0 + x1);
    cover.centres.push_back(along_x ? Vec2(along, across) : Vec2(across, along));
  }
  return cover;
}

bool CollisionChecker::coveredFree(const Cover& cover, const Pose2& pose) const {
  const double r = map_->resolution();
  const double need = cover.radius + std::numbers::sqrt2 * r;  // as surely_free_, per circle
  const double c = std::cos(pose.yaw);
  const double s = std::sin(pose.yaw);
  for (const auto& o : cover.centres) {
    const double x = pose.x + c * o.x() - s * o.y();
    const double y = pose.y + s * o.x() + c * o.y();
    const CellIndex cell = map_->worldToCell(x, y);
    // The circle must lie inside the map: cells beyond it count as collisions.
    if (cell.i * r < need || cell.j * r < need || (map_->width() - 1 - cell.i) * r < need ||
        (map_->height() - 1 - cell.j) * r < need) {
      return false;
    }
    if (distance_.at(cell.i, cell.j) < need) return false;
  }
  return true;
}

bool CollisionChecker::inCollision(const Pose2& pose) const {
  return polygonInCollision(robot_.footprint, cover_, surely_free_, surely_colliding_, pose);
}

bool CollisionChecker::bodyInCollision(const Pose2& pose) const {
  if (robot_.footprint_padding <= 0.0) return inCollision(pose);
  return polygonInCollision(body_, body_cover_, body_surely_free_, body_surely_colliding_, pose);
}

bool CollisionChecker::polygonInCollision(const std::vector<Vec2>& polygon, const Cover& cover,
                                          double surely_free, double surely_colliding,
                                          const Pose2& pose) const {
  const CellIndex c = map_->worldToCell(pose.x, pose.y);
  if (!map_->inBounds(c.i, c.j)) return true;
  const double d = distance_.at(c.i, c.j);
  if (d < surely_colliding) return true;
  const double rc = surely_free;
  const bool near_edge = c.i * map_->resolution() < rc || c.j * map_->resolution() < rc ||
                         (map_->width() - 1 - c.i) * map_->resolution() < rc ||
                         (map_->height() - 1 - c.j) * map_->resolution() < rc;
  if (d >= surely_free && !near_edge) return false;
  if (cover.centres.size() > 1 && coveredFree(cover, pose)) return false;
  const Vec2 centre = map_->cellCenter(c.i, c.j);
  // Visits the cells in place (no list to build) and stops at the first blocking one.
  return visitFootprintCells(polygon, {pose.x - centre.x(), pose.y - centre.y(), pose.yaw}, map_->resolution(),
                             [&](int di, int dj) {
                               const int i = c.i + di;
                               const int j = c.j + dj;
                               return !map_->inBounds(i, j) || blocking(i, j);
                             });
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
  MarginExit margin(checker);
  for (std::size_t k = 0; k < out.trajectory.size(); ++k) {
    if (margin.blocked(out.trajectory.points[k].pose())) {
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
