#pragma once
// Whether two routes towards the same goal pass an obstacle on different sides: the paper's
// "switching between either side of a crop of trees", told apart from a route that only drifts.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/trajectory.hpp"

namespace tseasl {

/// True when a lethal cell of `map` lies between trajectories `a` and `b`: inside the region the
/// two enclose together with the segments joining their starts and their ends (`b` taken from its
/// point nearest a's start), and farther than `clearance` metres from both. Routes that pass every
/// obstacle on the same side enclose none, however far apart they drift; a lethal cell within
/// `clearance` of a route (one it runs into, for the robot's inscribed radius) does not count.
[[nodiscard]] bool passObstaclesOnDifferentSides(const CostMap& map, const Trajectory& a, const Trajectory& b,
                                                 double clearance);

}  // namespace tseasl
