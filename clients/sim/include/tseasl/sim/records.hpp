#pragma once
// Per-cycle records as CSV, and the worlds the simulator and the experiment share.

#include "tseasl/sim/robot_run.hpp"

#include <filesystem>
#include <ostream>
#include <vector>

namespace tseasl::sim {

void writeCsvHeader(std::ostream& out);
void writeCsvRow(std::ostream& out, const CycleRecord& r);

struct Scenario {
  CostMap world;
  RobotState start;
  Pose2 goal;
};

/// A seeded forest of `size_m` x `size_m` at 0.2 m with the start (5, size/2) heading east and
/// the goal (size - 5, size/2) kept clear. With `hills`, the trees stand on seeded ground
/// (generateTerrain: hills, ridges and gullies, the same seed), levelled within 2 m of the start
/// and the goal and blending into the hills by 8 m, so that both are places a robot can stand.
[[nodiscard]] Scenario forestScenario(std::uint64_t seed, double size_m, double tree_cover,
                                      int brush_max_cost, bool hills = false);

/// Levels `map`'s elevation around `at`: flat within `flat_m`, blending back into the ground by
/// `blend_m` (a smooth step).
void levelAround(CostMap& map, const Vec2& at, double flat_m = 2.0, double blend_m = 8.0);

}  // namespace tseasl::sim
