#include "tseasl/core/grid_dijkstra.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

namespace tseasl {

void GridDijkstra::reset(int width, int height, const std::vector<float>& weights,
                         bool allow_corner_cutting) {
  corner_cutting_ = allow_corner_cutting;
  width_ = width;
  height_ = height;
  weights_ = &weights;
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  g_.assign(n, std::numeric_limits<double>::infinity());
  settled_.assign(n, 0);
  heap_.clear();
  expansions_ = 0;
}

void GridDijkstra::addSource(int i, int j) {
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return;
  const auto c = static_cast<std::uint32_t>(j * width_ + i);
  if (!std::isfinite((*weights_)[c])) return;
  g_[c] = 0.0;
  heap_.push_back({0.0, c});
  std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
}

double GridDijkstra::value(int i, int j) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return kInf;
  const auto c = static_cast<std::uint32_t>(j * width_ + i);
  if (settled_[c] == 0) expandUntil(c);
  return settled_[c] != 0 ? g_[c] : kInf;
}

void GridDijkstra::expandAll() {
  expandUntil(std::numeric_limits<std::uint32_t>::max());
}

void GridDijkstra::expandUntil(std::uint32_t target) {
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const Entry e = heap_.back();
    heap_.pop_back();
    if (settled_[e.cell] != 0 || e.key > g_[e.cell]) continue;
    settled_[e.cell] = 1;
    ++expansions_;
    relax(e.cell, e.key);
    if (e.cell == target) return;
  }
}

void GridDijkstra::relax(std::uint32_t from, double g) {
  const auto& w = *weights_;
  const int i = static_cast<int>(from % static_cast<std::uint32_t>(width_));
  const int j = static_cast<int>(from / static_cast<std::uint32_t>(width_));
  const double wf = w[from];
  bool open[3][3] = {};
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      const int ni = i + di;
      const int nj = j + dj;
      open[dj + 1][di + 1] = ni >= 0 && nj >= 0 && ni < width_ && nj < height_ &&
                             std::isfinite(w[static_cast<std::size_t>(nj * width_ + ni)]);
    }
  }
  constexpr double kDiag = std::numbers::sqrt2;
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      if ((di == 0 && dj == 0) || !open[dj + 1][di + 1]) continue;
      const bool diagonal = di != 0 && dj != 0;
      if (diagonal && !corner_cutting_ && (!open[1][di + 1] || !open[dj + 1][1])) continue;
      const auto n = static_cast<std::uint32_t>((j + dj) * width_ + (i + di));
      if (settled_[n] != 0) continue;
      const double step = (diagonal ? kDiag : 1.0) * 0.5 * (wf + static_cast<double>(w[n]));
      const double ng = g + step;
      if (ng < g_[n]) {
        g_[n] = ng;
        heap_.push_back({ng, n});
        std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
      }
    }
  }
}

}  // namespace tseasl
