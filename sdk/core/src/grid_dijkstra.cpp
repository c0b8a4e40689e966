#include "tseasl/core/grid_dijkstra.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>

namespace tseasl {

void GridDijkstra::reset(int width, int height, const std::vector<float>& weights,
                         bool allow_corner_cutting) {
  owned_weights_ = weights;
  startSearch(width, height, allow_corner_cutting, false);
  // The vector's buffer, not `this`: it moves with the object.
  weight_ = [w = owned_weights_.data(), row = static_cast<std::size_t>(width)](int i, int j) {
    return w[static_cast<std::size_t>(j) * row + static_cast<std::size_t>(i)];
  };
}

void GridDijkstra::reset(int width, int height, WeightFunction weight, bool allow_corner_cutting,
                         bool same_weights) {
  owned_weights_.clear();
  startSearch(width, height, allow_corner_cutting, same_weights);
  weight_ = std::move(weight);
}

void GridDijkstra::startSearch(int width, int height, bool allow_corner_cutting, bool same_weights) {
  corner_cutting_ = allow_corner_cutting;
  const auto n = static_cast<std::size_t>(width + 2) * static_cast<std::size_t>(height + 2);
  if (width != width_ || height != height_ || cells_.size() != n) {
    width_ = width;
    height_ = height;
    cells_.resize(n);
    epoch_ = 0;
  } else if (!same_weights || epoch_ >= 0x7ffffff0U || cells_.residentBytes() > kKeptRecordBytes) {
    cells_.clear();
    epoch_ = 0;
  }
  ++epoch_;
  heap_.clear();
  order_.clear();
  sources_.clear();
  expansions_ = 0;
}

float GridDijkstra::askWeight(std::uint32_t p) const {
  const auto pw = static_cast<std::uint32_t>(width_ + 2);
  const int i = static_cast<int>(p % pw) - 1;
  const int j = static_cast<int>(p / pw) - 1;
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return kInfinity;
  return weight_(i, j);
}

void GridDijkstra::addSource(int i, int j) {
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return;
  const std::uint32_t c = padded(i, j);
  if (!std::isfinite(weightAt(c))) return;
  cells_[c].g = 0.0;
  cells_[c].stamp = 2 * epoch_;
  sources_.push_back(c);
  heap_.push_back({0.0, c});
  std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
}

double GridDijkstra::value(int i, int j) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return kInf;
  const std::uint32_t c = padded(i, j);
  // A blocked cell is never settled: asking for it must not expand the whole grid.
  if (!std::isfinite(weightAt(c))) return kInf;
  if (!settled(c)) expandUntil(c);
  return settled(c) ? cells_[c].g : kInf;
}

void GridDijkstra::expandAll() {
  expandUntil(std::numeric_limits<std::uint32_t>::max());
}

void GridDijkstra::expandUntil(std::uint32_t target) {
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const Entry e = heap_.back();
    heap_.pop_back();
    if (settled(e.cell) || e.key > g(e.cell)) continue;
    cells_[e.cell].stamp = 2 * epoch_ + 1;
    order_.push_back(e.cell);
    ++expansions_;
    relax(e.cell, e.key);
    if (e.cell == target) return;
  }
}

void GridDijkstra::relax(std::uint32_t from, double g_from) {
  const auto pw = static_cast<std::ptrdiff_t>(width_ + 2);
  const auto c = static_cast<std::ptrdiff_t>(from);
  const double wf = cells_[from].w;
  constexpr double kDiag = std::numbers::sqrt2;
  const auto w = [this](std::ptrdiff_t n) { return weightAt(static_cast<std::uint32_t>(n)); };
  auto visit = [&](std::ptrdiff_t n, float wn, double length) {
    const auto u = static_cast<std::uint32_t>(n);
    if (settled(u) || !std::isfinite(wn)) return;
    const double ng = g_from + length * 0.5 * (wf + static_cast<double>(wn));
    if (ng < g(u)) {
      cells_[u].g = ng;
      cells_[u].stamp = 2 * epoch_;
      heap_.push_back({ng, u});
      std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
    }
  };
  const float we = w(c + 1);
  const float ww = w(c - 1);
  const float wn = w(c + pw);
  const float ws = w(c - pw);
  visit(c + 1, we, 1.0);
  visit(c - 1, ww, 1.0);
  visit(c + pw, wn, 1.0);
  visit(c - pw, ws, 1.0);
  const bool east = std::isfinite(we);
  const bool west = std::isfinite(ww);
  const bool north = std::isfinite(wn);
  const bool south = std::isfinite(ws);
  // A diagonal step needs both orthogonal neighbours open, unless corner cutting is allowed.
  if (corner_cutting_ || (east && north)) visit(c + 1 + pw, w(c + 1 + pw), kDiag);
  if (corner_cutting_ || (west && north)) visit(c - 1 + pw, w(c - 1 + pw), kDiag);
  if (corner_cutting_ || (east && south)) visit(c + 1 - pw, w(c + 1 - pw), kDiag);
  if (corner_cutting_ || (west && south)) visit(c - 1 - pw, w(c - 1 - pw), kDiag);
}

std::size_t GridDijkstra::updateWeights(WeightFunction weight,
                                        const std::vector<std::uint32_t>& maybe_changed) {
  owned_weights_.clear();
  weight_ = std::move(weight);
  // The least key in the queue bounds every unsettled cell's value from below.
  double bound = std::numeric_limits<double>::infinity();
  for (const Entry& e : heap_) {
    if (!settled(e.cell) && e.key <= g(e.cell)) bound = std::min(bound, e.key);
  }
  const auto pw = static_cast<std::ptrdiff_t>(width_ + 2);
  const std::array<std::ptrdiff_t, 8> around{1, -1, pw, -pw, 1 + pw, -1 + pw, 1 - pw, -1 - pw};
  bool any = false;
  for (const std::uint32_t p : maybe_changed) {
    Cell& c = cells_[p];
    // A weight never asked for was never part of a step: the search asks the new function later.
    if (c.w == 0.0F) continue;
    const float now = askWeight(p);
    if (now == c.w) continue;
    c.w = now;
    any = true;
    if (settled(p)) bound = std::min(bound, c.g);
    for (const auto d : around) {
      const auto n = static_cast<std::uint32_t>(static_cast<std::ptrdiff_t>(p) + d);
      if (settled(n)) bound = std::min(bound, cells_[n].g);
    }
  }
  if (!any) return 0;
  // A changed source: everything goes (the values are measured from it).
  if (!(bound > 0.0)) {
    const std::vector<std::uint32_t> sources = sources_;
    const std::size_t unsettled = order_.size();
    ++epoch_;
    if (epoch_ >= 0x7ffffff0U) {
      cells_.clear();
      epoch_ = 1;
    }
    heap_.clear();
    order_.clear();
    sources_.clear();
    const auto pwu = static_cast<std::uint32_t>(width_ + 2);
    for (const auto p : sources) addSource(static_cast<int>(p % pwu) - 1, static_cast<int>(p / pwu) - 1);
    return unsettled;
  }
  // Unsettle what lies at or beyond the bound; with the queue's cells, they are what the kept
  // cells reach next.
  std::vector<std::uint32_t> again;
  while (!order_.empty() && !(cells_[order_.back()].g < bound)) {
    again.push_back(order_.back());
    order_.pop_back();
  }
  const std::size_t unsettled = again.size();
  for (const Entry& e : heap_) {
    if (!settled(e.cell)) again.push_back(e.cell);
  }
  heap_.clear();
  for (const auto p : again) cells_[p].stamp = 0;
  // Each one's value from its kept neighbours, as relax() would have given it.
  constexpr double kDiag = std::numbers::sqrt2;
  for (const auto p : again) {
    if (cells_[p].stamp == 2 * epoch_) continue;  // listed twice
    const float wp = weightAt(p);
    if (!std::isfinite(wp)) continue;
    double best = std::numeric_limits<double>::infinity();
    const auto c = static_cast<std::ptrdiff_t>(p);
    const auto step = [&](std::ptrdiff_t n, double length) {
      const auto u = static_cast<std::uint32_t>(n);
      if (!settled(u)) return;
      best = std::min(
          best, cells_[u].g + length * 0.5 * (static_cast<double>(cells_[u].w) + static_cast<double>(wp)));
    };
    const bool east = std::isfinite(weightAt(static_cast<std::uint32_t>(c + 1)));
    const bool west = std::isfinite(weightAt(static_cast<std::uint32_t>(c - 1)));
    const bool north = std::isfinite(weightAt(static_cast<std::uint32_t>(c + pw)));
    const bool south = std::isfinite(weightAt(static_cast<std::uint32_t>(c - pw)));
    step(c + 1, 1.0);
    step(c - 1, 1.0);
    step(c + pw, 1.0);
    step(c - pw, 1.0);
    // The diagonal from a neighbour n = p + d needs the cells p + d.x and p + d.y, the same two
    // the step from n to p needs.
    if (corner_cutting_ || (east && north)) step(c + 1 + pw, kDiag);
    if (corner_cutting_ || (west && north)) step(c - 1 + pw, kDiag);
    if (corner_cutting_ || (east && south)) step(c + 1 - pw, kDiag);
    if (corner_cutting_ || (west && south)) step(c - 1 - pw, kDiag);
    if (std::isfinite(best)) {
      cells_[p].g = best;
      cells_[p].stamp = 2 * epoch_;
      heap_.push_back({best, p});
    }
  }
  std::make_heap(heap_.begin(), heap_.end(), std::greater<>());
  return unsettled;
}

}  // namespace tseasl
