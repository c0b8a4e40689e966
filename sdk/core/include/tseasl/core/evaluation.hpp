#pragma once
// Collision checking against a cost map and evaluation of a given path: speed caps, the
// forward-backward velocity profile, duration, first colliding sample.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/lattice.hpp"
#include "tseasl/core/map_ops.hpp"
#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/trajectory.hpp"

#include <algorithm>
#include <memory>
#include <vector>

namespace tseasl {

/// Footprint collision checks on one map: a distance-field test first (surely free beyond the
/// circumscribed radius, surely in collision inside the inscribed radius), the oriented
/// footprint's cells otherwise. Poses whose footprint leaves the map collide.
///
/// A terrain-aware checker also holds the robot to its attitude limits on a map with elevation
/// (terrain.hpp): evaluations then cap speeds by the attitude, correct acceleration and braking
/// by the slope, and count a pose beyond the limits as infeasible. A 2D checker (the default)
/// only reports the attitude.
class CollisionChecker {
 public:
  CollisionChecker(std::shared_ptr<const CostMap> map, const RobotModel& robot, UnknownCellPolicy policy,
                   bool terrain_aware = false);

  /// True when the attitude limits apply: terrain-aware and the map has elevation.
  [[nodiscard]] bool terrainAware() const { return terrain_aware_; }
  /// How much of its attitude limits the robot uses at `pose` (terrain.hpp's attitudeUse; 0
  /// without elevation).
  [[nodiscard]] double attitudeUseAt(const Pose2& pose) const;
  /// terrainAware() and the pose is beyond the attitude limits.
  [[nodiscard]] bool attitudeBlocked(const Pose2& pose) const {
    return terrain_aware_ && attitudeUseAt(pose) > 1.0;
  }

  [[nodiscard]] bool inCollision(const Pose2& pose) const;
  /// The same check for the robot's body (the footprint without its padding).
  [[nodiscard]] bool bodyInCollision(const Pose2& pose) const;
  /// Checks for the poses of a turn in place sampled kTurnSampleShift cells of the footprint's
  /// farthest point apart (turnSampleStep()): the footprint (or body) grown by half that, so that
  /// free samples prove the whole sweep between them free.
  [[nodiscard]] bool turnInCollision(const Pose2& pose) const;
  [[nodiscard]] bool bodyTurnInCollision(const Pose2& pose) const;
  /// Radians between the samples of a turn in place that turnInCollision covers.
  [[nodiscard]] double turnSampleStep() const { return turn_step_; }
  [[nodiscard]] const CostMap& map() const { return *map_; }
  [[nodiscard]] const std::shared_ptr<const CostMap>& mapPtr() const { return map_; }
  /// Exact up to distanceField().maxDistance() (at least surelyFreeDistance() of every shape the
  /// checks use), +infinity beyond; tiles are computed when first read.
  [[nodiscard]] const DistanceField& distanceField() const { return distance_; }
  [[nodiscard]] const RobotModel& robot() const { return robot_; }
  [[nodiscard]] const UnknownCellPolicy& policy() const { return policy_; }
  /// Distance at or above which a cell-centre distance proves the footprint free.
  [[nodiscard]] double surelyFreeDistance() const { return padded_.surely_free; }
  /// Distance below which a cell-centre distance proves a collision.
  [[nodiscard]] double surelyCollidingDistance() const { return padded_.surely_colliding; }
  /// True when the cell is blocking (lethal, or unknown under a lethal policy).
  [[nodiscard]] bool blocking(int i, int j) const {
    return policy_.effective(map_->at(i, j)) == cost::kLethal;
  }

 private:
  /// A polygon with what its checks precompute: circles (body frame) whose union covers it,
  /// tighter than its circumscribed circle for long footprints, and the cell-centre distances
  /// that prove a pose free or colliding without rasterising.
  struct Shape {
    std::vector<Vec2> polygon;
    std::vector<Vec2> cover_centres;
    double cover_radius = 0.0;
    double surely_free = 0.0;
    double surely_colliding = 0.0;
  };
  [[nodiscard]] static Shape shapeOf(std::vector<Vec2> polygon, double resolution);
  /// True when a disc of `reach` metres around the cell stays inside the map.
  [[nodiscard]] bool clearOfMapEdge(const CellIndex& c, double reach) const;
  [[nodiscard]] bool coveredFree(const Shape& shape, const Pose2& pose) const;
  [[nodiscard]] bool shapeInCollision(const Shape& shape, const Pose2& pose) const;

  std::shared_ptr<const CostMap> map_;
  RobotModel robot_;
  UnknownCellPolicy policy_;
  bool terrain_aware_ = false;
  Shape padded_;  ///< the footprint every check uses
  Shape body_;    ///< without its padding (the same as padded_ when there is none)
  double turn_step_ = 0.0;
  Shape padded_turning_;  ///< both grown to cover a turn's sweep between samples
  Shape body_turning_;
  /// Exact up to the farthest distance a check compares with (the shapes' surely_free), computed
  /// where the checks read it.
  DistanceField distance_;
};

/// Checks the poses of a path in order, from where the robot is: a robot that starts inside its
/// footprint padding (a newly seen obstacle within the margin) may leave it. Poses count as
/// blocked when the padded footprint collides, except for the leading poses still inside the
/// margin, for which only the body counts. Once a pose is clear of the margin, the padding applies
/// to every later pose.
class MarginExit {
 public:
  explicit MarginExit(const CollisionChecker& checker) : checker_(checker) {}
  [[nodiscard]] bool blocked(const Pose2& pose) {
    if (!leaving_) return checker_.inCollision(pose);
    if (!checker_.inCollision(pose)) {
      leaving_ = false;
      return false;
    }
    return checker_.bodyInCollision(pose);
  }
  /// The same for a pose of a turn in place (sampled CollisionChecker::turnSampleStep() apart).
  [[nodiscard]] bool blockedTurning(const Pose2& pose) {
    if (!leaving_) return checker_.turnInCollision(pose);
    if (!checker_.turnInCollision(pose)) {
      leaving_ = false;
      return false;
    }
    return checker_.bodyTurnInCollision(pose);
  }

 private:
  const CollisionChecker& checker_;
  bool leaving_ = true;
};

/// Forward-backward velocity profile over samples with arc length s and caps: starts at
/// min(v_start, cap[0]), accelerates at most `accel`, decelerates at most `decel`, ends at
/// min(v_end, cap.back()). Writes v and t into the trajectory; returns the duration (s), +inf
/// when a cap of zero makes the path impassable.
double applyVelocityProfile(Trajectory& traj, const std::vector<double>& caps, double v_start, double v_end,
                            double accel, double decel);

/// The same for the attitude: a robot that stands beyond its attitude limits (it slipped, or a
/// planner keeps a margin inside the robot's own limits, attitude_margin) may leave. The leading
/// points still beyond the limits are held only to go no deeper than where the robot stands
/// (allowance(): the first point's use, plus kDeeper); once a point is within the limits, every
/// later one must be, and a path must get back within them. Uses as attitudeUse gives them (1 = at
/// the limits).
class AttitudeExit {
 public:
  /// Room to go deeper while leaving (some ways out first tilt a little more).
  static constexpr double kDeeper = 5e-3;
  explicit AttitudeExit(double start_use)
      : leaving_(start_use > 1.0), allowance_(std::max(start_use, 1.0) + kDeeper) {}
  [[nodiscard]] bool blocked(double use) {
    if (leaving_ && use <= 1.0) leaving_ = false;
    return use > (leaving_ ? allowance_ : 1.0);
  }
  [[nodiscard]] bool leaving() const { return leaving_; }
  [[nodiscard]] double allowance() const { return allowance_; }
  /// The use a point's speed cap is taken at: a point still leaving drives at the cap of the
  /// limits (speedCapForAttitudeUse is 0 beyond them).
  [[nodiscard]] double capUse(double use) const { return leaving_ ? std::min(use, 1.0) : use; }

 private:
  bool leaving_;
  double allowance_;
};

struct PathEvaluation {
  Trajectory trajectory;  ///< the input geometry with speeds, yaw rates and times
  double duration = 0.0;  ///< seconds; +inf if impassable
  /// The comparison cost (s): the duration with reverse time weighted by the robot's
  /// reverse.cost_factor (equal to the duration for a path without reverse).
  double cost = 0.0;
  bool collision_free = true;
  int first_collision = -1;  ///< index of the first colliding sample, -1 if none
  /// On a map with elevation: whether every point is within the robot's attitude limits (the
  /// leading ones of a path from beyond them as AttitudeExit allows), the first that is not (-1
  /// if none), and the largest |roll| and |pitch| (rad) along the way.
  bool attitude_ok = true;
  int first_attitude_violation = -1;
  double max_abs_roll = 0.0;
  double max_abs_pitch = 0.0;
  /// The attitude limits applied (a terrain-aware checker on a map with elevation).
  bool attitude_limited = false;
  /// The robot can follow it: free of collisions and, where the limits apply, within them.
  [[nodiscard]] bool feasible() const { return collision_free && (attitude_ok || !attitude_limited); }
};

/// Speed cap per point: curvature (max speed, lateral acceleration, reverse.max_speed for points
/// reached in reverse), terrain under the point and, for a terrain-aware checker, the attitude
/// there (attitudeSpeedCap; the leading points of a path from beyond the limits at the cap of the
/// limits, AttitudeExit); 0 in a turn in place.
[[nodiscard]] std::vector<double> speedCaps(const Trajectory& traj, const CollisionChecker& checker);

/// Times a trajectory with its speed caps: each motion segment from rest to rest (the first from
/// `start_speed` when the robot already moves the segment's way: positive forward, negative in
/// reverse), every segment that drives by the forward-backward profile, every turn in place by the
/// yaw-rate profile of RobotModel::turnInPlaceAt. Writes v (signed), omega and t; returns the
/// duration (+inf when a cap of zero makes a stretch impassable) and, in `cost`, the duration with
/// reverse time weighted by reverse.cost_factor. With `on_slopes`, each step's acceleration and
/// braking are those the ground leaves (slopeLimits at the points' pitch, the worse of the step's
/// two ends, the way the robot drives).
double timeTrajectory(Trajectory& traj, const std::vector<double>& caps, double start_speed,
                      const RobotModel& robot, double* cost = nullptr, bool on_slopes = false);

/// Evaluates a geometric path on the checker's map from the robot's current (signed) speed to
/// rest at the end: speed caps, velocity profile, duration, cost, first colliding sample and, on
/// a map with elevation, every point's roll and pitch (the limits applied when the checker is
/// terrain-aware). Samples
/// denser than `max_sample_step` are kept as they are; sparser paths are resampled first, and turns
/// in place are checked at headings no farther apart than moves the footprint's farthest point by
/// `max_sample_step` (its sweep).
[[nodiscard]] PathEvaluation evaluatePath(const Trajectory& path, double start_speed,
                                          const CollisionChecker& checker, double max_sample_step = 0.1);

/// The path with its turns in place sampled at headings at most `max_yaw_step` rad apart (other
/// points as they are).
[[nodiscard]] Trajectory densifyTurns(const Trajectory& path, double max_yaw_step);

}  // namespace tseasl
