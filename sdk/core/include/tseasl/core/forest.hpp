#pragma once
// Seeded, reproducible forests for examples, tests and the simulated robot: trees (lethal discs
// of varied radius) clustered into crops by Perlin noise, clearings where the noise is low, and a
// brush layer of traversal cost from a second noise field. The same options and seed give the
// same map on every machine (no standard-library distributions are used).

#include "tseasl/core/costmap.hpp"

#include <cstdint>
#include <vector>

namespace tseasl {

/// 2D Perlin gradient noise in [-1, 1] with a permutation table drawn from a seed.
class PerlinNoise {
 public:
  explicit PerlinNoise(std::uint64_t seed);
  [[nodiscard]] double at(double x, double y) const;
  /// Sum of `octaves` octaves (each twice the frequency, half the amplitude), normalised to [-1, 1].
  [[nodiscard]] double fractal(double x, double y, int octaves) const;

 private:
  std::vector<int> perm_;
};

/// splitmix64: a tiny, portable pseudo-random generator.
class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller, two draws).
  double gaussian();

 private:
  std::uint64_t state_;
};

struct ForestOptions {
  double width_m = 100.0;
  double height_m = 100.0;
  double resolution = 0.2;
  double origin_x = 0.0;
  double origin_y = 0.0;
  double tree_cover = 0.08;       ///< fraction of the area covered by trunks and crowns
  double min_tree_radius = 0.25;  ///< m
  double max_tree_radius = 0.8;   ///< m
  double cluster_scale = 18.0;    ///< m, feature size of the crops of trees
  double clearing_level = -0.15;  ///< no trees where the cluster noise is below this
  double brush_scale = 7.0;       ///< m, feature size of the brush
  int brush_max_cost = 140;       ///< highest brush cost (0 disables brush)
  std::uint64_t seed = 1;
  struct KeepClear {
    double x, y, radius;
  };
  std::vector<KeepClear> keep_clear;  ///< discs with no trees (start and goal areas)
};

[[nodiscard]] CostMap generateForest(const ForestOptions& options);

}  // namespace tseasl
