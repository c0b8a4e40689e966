#pragma once
// Worlds and helpers for the integration tests against a real server.

#include "server_process.hpp"

#include "tseasl/client/client.hpp"
#include "tseasl/core/forest.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

namespace tseasl::test {

inline std::filesystem::path defaultConfig() {
  return std::filesystem::path(TSEASL_SOURCE_DIR) / "deploy/config/default.yaml";
}
inline std::filesystem::path testConfig(const std::string& name) {
  return std::filesystem::path(TSEASL_SOURCE_DIR) / "tests/integration/configs" / name;
}

/// A seeded 40 m x 40 m forest at 0.2 m with the start (4, 20) and goal (36, 20) areas clear.
inline CostMap smallForest(std::uint64_t seed, double tree_cover = 0.06, Pose2 goal = {36.0, 20.0, 0.0}) {
  ForestOptions o;
  o.width_m = 40.0;
  o.height_m = 40.0;
  o.resolution = 0.2;
  o.tree_cover = tree_cover;
  o.seed = seed;
  o.keep_clear = {{4.0, 20.0, 3.0}, {goal.x, goal.y, 3.0}};
  return generateForest(o);
}
inline RobotState smallForestStart() {
  return {{4.0, 20.0, 0.0}, 0.0};
}
inline Pose2 smallForestGoal() {
  return {36.0, 20.0, 0.0};
}

/// Sends map, state and goal; fails the test on a send error.
inline void sendWorld(client::Session& s, const CostMap& map, const RobotState& start, const Pose2& goal) {
  ASSERT_TRUE(s.sendMap(map).ok());
  ASSERT_TRUE(s.sendState(start).ok());
  ASSERT_TRUE(s.sendGoal(goal, 1).ok());
}

/// Where the robot is `seconds` along a trajectory.
inline RobotState stateAfter(const v1::Trajectory& t, double seconds) {
  const v1::TrajectoryPoint* p = &t.points(0);
  for (const auto& q : t.points()) {
    if (q.t() > seconds) break;
    p = &q;
  }
  return {{p->x(), p->y(), p->yaw()}, p->v()};
}

/// The CSV's rows as maps from column name to value.
inline std::vector<std::map<std::string, std::string>> readCsv(const std::filesystem::path& file) {
  std::ifstream csv(file);
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string f; std::getline(header, f, ',');) names.push_back(f);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(csv, line)) {
    std::map<std::string, std::string> row;
    std::stringstream fields(line);
    std::size_t k = 0;
    for (std::string f; std::getline(fields, f, ',') && k < names.size(); ++k) row[names[k]] = f;
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace tseasl::test
