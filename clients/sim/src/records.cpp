#include "tseasl/sim/records.hpp"

#include "tseasl/core/terrain.hpp"

#include <algorithm>
#include <cmath>

#include "tseasl/core/forest.hpp"

namespace tseasl::sim {

void writeCsvHeader(std::ostream& out) {
  out << "robot,profile,cycle,sim_time_s,x,y,yaw,speed,route,cost_now,cost_prev_updated,cost_prev_repaired,"
         "alpha,"
         "distance_to_prev,prev_collided,mhd,mhd_defined,plan_ms,cycle_ms,round_trip_ms,expansions,patch_"
         "cells,"
         "interventions,near_misses,recovery,recoveries,error,prev_blocked,side_change,planned_reverse_m,"
         "planned_turns,server,resumed,lost,heuristic,context_bytes\n";
}

void writeCsvRow(std::ostream& out, const CycleRecord& r) {
  out << r.robot_id << ',' << r.profile << ',' << r.cycle << ',' << r.sim_time_s << ',' << r.pose.x << ','
      << r.pose.y << ',' << r.pose.yaw << ',' << r.speed << ',' << r.route << ',' << r.cost_now << ','
      << r.cost_prev_updated << ',' << r.cost_prev_repaired << ',' << r.alpha << ',' << r.distance_to_prev
      << ',' << (r.prev_collided ? 1 : 0) << ',' << r.mhd << ',' << (r.mhd_defined ? 1 : 0) << ','
      << r.plan_ms << ',' << r.cycle_ms << ',' << r.round_trip_ms << ',' << r.expansions << ','
      << r.patch_cells << ',' << r.interventions << ',' << r.near_misses << ',' << r.recovery << ','
      << r.recoveries << ',' << '"' << r.error << '"' << ',' << r.prev_blocked << ',' << r.side_change << ','
      << r.planned_reverse_m << ',' << r.planned_turns << ',' << r.server << ',' << (r.resumed ? 1 : 0) << ','
      << (r.lost ? 1 : 0) << ',' << r.heuristic << ',' << r.context_bytes << '\n';
}

void levelAround(CostMap& map, const Vec2& at, double flat_m, double blend_m) {
  if (!map.hasElevation()) return;
  const double centre = elevationAt(map, at.x(), at.y());
  if (!std::isfinite(centre)) return;
  auto& z = map.mutableElevation();
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const double r = (map.cellCenter(i, j) - at).norm();
      if (r >= blend_m) continue;
      const double u = std::clamp((r - flat_m) / (blend_m - flat_m), 0.0, 1.0);
      const double keep = u * u * (3.0 - 2.0 * u);
      float& v = z[map.index(i, j)];
      v = static_cast<float>(centre + keep * (static_cast<double>(v) - centre));
    }
  }
}

Scenario forestScenario(std::uint64_t seed, double size_m, double tree_cover, int brush_max_cost,
                        bool hills) {
  ForestOptions o;
  o.width_m = size_m;
  o.height_m = size_m;
  o.resolution = 0.2;
  o.tree_cover = tree_cover;
  o.brush_max_cost = brush_max_cost;
  o.seed = seed;
  const double mid = size_m / 2.0;
  o.keep_clear = {{5.0, mid, 3.5}, {size_m - 5.0, mid, 3.5}};
  Scenario sc{generateForest(o), {{5.0, mid, 0.0}, 0.0}, {size_m - 5.0, mid, 0.0}};
  if (hills) {
    TerrainOptions t;
    t.seed = seed;
    sc.world.setElevation(generateTerrain(sc.world.info(), t).z);
    levelAround(sc.world, sc.start.pose.position());
    levelAround(sc.world, sc.goal.position());
  }
  return sc;
}

}  // namespace tseasl::sim
