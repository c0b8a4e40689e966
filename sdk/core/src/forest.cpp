#include "tseasl/core/forest.hpp"

#include "tseasl/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tseasl {

std::uint64_t SeededRandom::next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double SeededRandom::gaussian() {
  const double u1 = 1.0 - uniform();  // (0, 1], so the logarithm is finite
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

PerlinNoise::PerlinNoise(std::uint64_t seed) : perm_(512) {
  std::vector<int> p(256);
  for (int k = 0; k < 256; ++k) p[static_cast<std::size_t>(k)] = k;
  SeededRandom rng(seed);
  for (std::size_t k = 255; k > 0; --k) std::swap(p[k], p[rng.next() % (k + 1)]);
  for (std::size_t k = 0; k < 512; ++k) perm_[k] = p[k % 256];
}

double PerlinNoise::at(double x, double y) const {
  auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  auto grad = [](int h, double dx, double dy) {
    switch (h & 7) {
      case 0: return dx + dy;
      case 1: return dx - dy;
      case 2: return -dx + dy;
      case 3: return -dx - dy;
      case 4: return dx;
      case 5: return -dx;
      case 6: return dy;
      default: return -dy;
    }
  };
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const int xi = static_cast<int>(fx) & 255;
  const int yi = static_cast<int>(fy) & 255;
  const double dx = x - fx;
  const double dy = y - fy;
  auto P = [this](int k) { return perm_[static_cast<std::size_t>(k)]; };
  const int aa = P(P(xi) + yi);
  const int ab = P(P(xi) + yi + 1);
  const int ba = P(P(xi + 1) + yi);
  const int bb = P(P(xi + 1) + yi + 1);
  const double u = fade(dx);
  const double v = fade(dy);
  const double x1 = grad(aa, dx, dy) + u * (grad(ba, dx - 1, dy) - grad(aa, dx, dy));
  const double x2 = grad(ab, dx, dy - 1) + u * (grad(bb, dx - 1, dy - 1) - grad(ab, dx, dy - 1));
  return std::clamp(x1 + v * (x2 - x1), -1.0, 1.0);
}

double PerlinNoise::fractal(double x, double y, int octaves) const {
  double sum = 0.0;
  double amp = 1.0;
  double norm = 0.0;
  double freq = 1.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * at(x * freq + 17.0 * o, y * freq + 31.0 * o);
    norm += amp;
    amp *= 0.5;
    freq *= 2.0;
  }
  return sum / norm;
}

CostMap generateForest(const ForestOptions& o) {
  if (!(o.resolution > 0.0) || !(o.width_m > 0.0) || !(o.height_m > 0.0)) {
    throw Error("forest: width, height and resolution must be positive");
  }
  if (!(o.min_tree_radius > 0.0) || o.max_tree_radius < o.min_tree_radius) {
    throw Error("forest: need 0 < min_tree_radius <= max_tree_radius");
  }
  if (o.tree_cover < 0.0 || o.tree_cover > 0.6) throw Error("forest: tree_cover must be in [0, 0.6]");
  GridInfo info;
  info.resolution = o.resolution;
  info.width = static_cast<int>(std::lround(o.width_m / o.resolution));
  info.height = static_cast<int>(std::lround(o.height_m / o.resolution));
  info.origin_x = o.origin_x;
  info.origin_y = o.origin_y;
  CostMap map(info, cost::kFree);

  const PerlinNoise clusters(o.seed * 2 + 1);
  const PerlinNoise brush(o.seed * 2 + 2);
  if (o.brush_max_cost > 0) {
    for (int j = 0; j < info.height; ++j) {
      for (int i = 0; i < info.width; ++i) {
        const Vec2 c = map.cellCenter(i, j);
        const double b = brush.fractal(c.x() / o.brush_scale, c.y() / o.brush_scale, 3);
        const double level = std::clamp((b - 0.1) / 0.6, 0.0, 1.0);
        map.set(i, j, static_cast<std::uint8_t>(std::lround(level * std::min(o.brush_max_cost, 252))));
      }
    }
  }

  // Trees: candidates uniform over the area, accepted with a probability that rises with the
  // cluster noise (crops), none in clearings; stop when the cover is reached.
  SeededRandom rng(o.seed);
  const double area = o.width_m * o.height_m;
  const double mean_r = 0.5 * (o.min_tree_radius + o.max_tree_radius);
  const double target = o.tree_cover * area;
  double covered = 0.0;
  const auto max_candidates =
      static_cast<std::size_t>(50.0 * target / (std::numbers::pi * mean_r * mean_r)) + 100;
  for (std::size_t n = 0; n < max_candidates && covered < target; ++n) {
    const double x = o.origin_x + rng.uniform(0.0, o.width_m);
    const double y = o.origin_y + rng.uniform(0.0, o.height_m);
    const double r = rng.uniform(o.min_tree_radius, o.max_tree_radius);
    const double accept = rng.uniform();
    const double c = clusters.fractal(x / o.cluster_scale, y / o.cluster_scale, 2);
    if (c < o.clearing_level) continue;
    const double p = std::pow((c - o.clearing_level) / (1.0 - o.clearing_level), 1.5);
    if (accept > p) continue;
    bool blocked = false;
    for (const auto& k : o.keep_clear) blocked = blocked || std::hypot(x - k.x, y - k.y) < k.radius + r;
    if (blocked) continue;
    const CellIndex lo = map.worldToCell(x - r, y - r);
    const CellIndex hi = map.worldToCell(x + r, y + r);
    for (int j = std::max(0, lo.j); j <= std::min(info.height - 1, hi.j); ++j) {
      for (int i = std::max(0, lo.i); i <= std::min(info.width - 1, hi.i); ++i) {
        if ((map.cellCenter(i, j) - Vec2(x, y)).norm() <= r) map.set(i, j, cost::kLethal);
      }
    }
    covered += std::numbers::pi * r * r;
  }
  return map;
}

}  // namespace tseasl
