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
  const auto pw = static_cast<std::size_t>(width + 2);
  const auto n = pw * static_cast<std::size_t>(height + 2);
  weights_.assign(n, kInfinity);
  for (int j = 0; j < height; ++j) {
    const auto* src = weights.data() + static_cast<std::ptrdiff_t>(j) * width;
    std::copy(src, src + width, weights_.begin() + static_cast<std::ptrdiff_t>(padded(0, j)));
  }
  g_.assign(n, std::numeric_limits<double>::infinity());
  settled_.assign(n, 0);
  heap_.clear();
  expansions_ = 0;
}

void GridDijkstra::addSource(int i, int j) {
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return;
  const std::uint32_t c = padded(i, j);
  if (!std::isfinite(weights_[c])) return;
  g_[c] = 0.0;
  heap_.push_back({0.0, c});
  std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
}

double GridDijkstra::value(int i, int j) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return kInf;
  const std::uint32_t c = padded(i, j);
  // A blocked cell is never settled: asking for it must not expand the whole grid.
  if (!std::isfinite(weights_[c])) return kInf;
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
  const float* w = weights_.data();
  const auto pw = static_cast<std::ptrdiff_t>(width_ + 2);
  const auto c = static_cast<std::ptrdiff_t>(from);
  const double wf = w[c];
  constexpr double kDiag = std::numbers::sqrt2;
  auto visit = [&](std::ptrdiff_t n, double length) {
    if (settled_[static_cast<std::size_t>(n)] != 0 || !std::isfinite(w[n])) return;
    const double ng = g + length * 0.5 * (wf + static_cast<double>(w[n]));
    if (ng < g_[static_cast<std::size_t>(n)]) {
      g_[static_cast<std::size_t>(n)] = ng;
      heap_.push_back({ng, static_cast<std::uint32_t>(n)});
      std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
    }
  };
  const bool east = std::isfinite(w[c + 1]);
  const bool west = std::isfinite(w[c - 1]);
  const bool north = std::isfinite(w[c + pw]);
  const bool south = std::isfinite(w[c - pw]);
  visit(c + 1, 1.0);
  visit(c - 1, 1.0);
  visit(c + pw, 1.0);
  visit(c - pw, 1.0);
  // A diagonal step needs both orthogonal neighbours open, unless corner cutting is allowed.
  if (corner_cutting_ || (east && north)) visit(c + 1 + pw, kDiag);
  if (corner_cutting_ || (west && north)) visit(c - 1 + pw, kDiag);
  if (corner_cutting_ || (east && south)) visit(c + 1 - pw, kDiag);
  if (corner_cutting_ || (west && south)) visit(c - 1 - pw, kDiag);
}

}  // namespace tseasl
