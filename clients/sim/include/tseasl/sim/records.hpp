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
/// the goal (size - 5, size/2) kept clear.
[[nodiscard]] Scenario forestScenario(std::uint64_t seed, double size_m, double tree_cover,
                                      int brush_max_cost);

}  // namespace tseasl::sim
