#include "tseasl/core/grid_dijkstra.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>

namespace tseasl {

GridDijkstra::RowWeightFunction GridDijkstra::rowsOf(WeightFunction weight) {
  return [weight = std::move(weight)](int i0, int j, int n, float* out) {
    for (int k = 0; k < n; ++k) out[k] = weight(i0 + k, j);
  };
}

void GridDijkstra::reset(int width, int height, const std::vector<float>& weights,
                         bool allow_corner_cutting) {
  owned_weights_ = weights;
  startSearch(width, height, allow_corner_cutting, false);
  // The vector's buffer, not `this`: it moves with the object.
  weights_ = [w = owned_weights_.data(), row = static_cast<std::size_t>(width)](int i0, int j, int n,
                                                                                float* out) {
    std::copy_n(w + static_cast<std::size_t>(j) * row + static_cast<std::size_t>(i0), n, out);
  };
}

void GridDijkstra::reset(int width, int height, WeightFunction weight, bool allow_corner_cutting,
                         bool same_weights) {
  reset(width, height, rowsOf(std::move(weight)), allow_corner_cutting, same_weights);
}

void GridDijkstra::reset(int width, int height, RowWeightFunction weights, bool allow_corner_cutting,
                         bool same_weights) {
  owned_weights_.clear();
  startSearch(width, height, allow_corner_cutting, same_weights);
  weights_ = std::move(weights);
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
  max_settled_ = 0.0;
  expansions_ = 0;
}

void GridDijkstra::askRow(std::uint32_t p) {
  const auto pw = static_cast<std::uint32_t>(width_ + 2);
  const int i = static_cast<int>(p % pw) - 1;
  const int j = static_cast<int>(p / pw) - 1;
  if (i < 0 || j < 0 || i >= width_ || j >= height_) {
    cells_[p].w = kInfinity;
    return;
  }
  const int i0 = i - i % kWeightRow;
  const int n = std::min(kWeightRow, width_ - i0);
  std::array<float, kWeightRow> row{};
  weights_(i0, j, n, row.data());
  Cell* first = &cells_[padded(i0, j)];
  for (int k = 0; k < n; ++k) {
    if (first[k].w == 0.0F) first[k].w = row[static_cast<std::size_t>(k)];
  }
}

void GridDijkstra::addSource(int i, int j) {
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return;
  const std::uint32_t c = padded(i, j);
  if (!std::isfinite(weightAt(c))) return;
  cells_[c].g = 0.0;
  cells_[c].stamp = 2 * epoch_;
  heap_.push_back({0.0, c});
  std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
}

double GridDijkstra::value(int i, int j) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return kInf;
  const std::uint32_t c = padded(i, j);
  // A blocked cell is never settled: asking for it must not expand the whole grid.
  if (!std::isfinite(weightAt(c))) return kInf;
  // A value is final once it is settled and no queued key is below it (after a repair a settled
  // cell may still be improved from a cell whose weight fell; without one the queue never holds a
  // lower key).
  for (std::uint64_t settles = 1;; ++settles) {
    if (settled(c)) {
      dropStale();
      if (heap_.empty() || !(heap_.front().key < cells_[c].g)) return cells_[c].g;
    }
    if (heap_.empty()) return kInf;
    if (settles % kInterruptEvery == 0 && interrupted_ && interrupted_()) {
      // Every path to an unsettled cell, and every improvement of a settled one, passes through a
      // queued cell.
      dropStale();
      return heap_.empty() ? (settled(c) ? cells_[c].g : kInf) : heap_.front().key;
    }
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const Entry e = heap_.back();
    heap_.pop_back();
    if (settled(e.cell) || e.key != g(e.cell)) continue;
    settle(e);
  }
}

void GridDijkstra::settle(const Entry& e) {
  cells_[e.cell].stamp = 2 * epoch_ + 1;
  max_settled_ = std::max(max_settled_, e.key);
  ++expansions_;
  relax(e.cell, e.key);
}

void GridDijkstra::dropStale() {
  while (!heap_.empty() && (settled(heap_.front().cell) || heap_.front().key != g(heap_.front().cell))) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    heap_.pop_back();
  }
}

void GridDijkstra::expandAll() {
  expandUntil(std::numeric_limits<std::uint32_t>::max());
}

void GridDijkstra::expandUntil(std::uint32_t target) {
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const Entry e = heap_.back();
    heap_.pop_back();
    if (settled(e.cell) || e.key != g(e.cell)) continue;
    settle(e);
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
    if (!std::isfinite(wn)) return;
    const double ng = g_from + length * 0.5 * (wf + static_cast<double>(wn));
    // A settled cell is improved only after a repair (a weight fell); it is then searched again.
    if (ng < g(u)) {
      cells_[u].g = ng;
      cells_[u].stamp = 2 * epoch_;
      push(ng, u);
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

double GridDijkstra::support(std::uint32_t p) {
  const float wp = weightAt(p);
  if (!std::isfinite(wp)) return std::numeric_limits<double>::infinity();
  const auto pw = static_cast<std::ptrdiff_t>(width_ + 2);
  const auto c = static_cast<std::ptrdiff_t>(p);
  double best = std::numeric_limits<double>::infinity();
  const auto step = [&](std::ptrdiff_t n, double length) {
    const auto u = static_cast<std::uint32_t>(n);
    if (!settled(u)) return;
    // As relax() sums it: the step from u to p.
    best = std::min(
        best, cells_[u].g + length * 0.5 * (static_cast<double>(cells_[u].w) + static_cast<double>(wp)));
  };
  const bool east = std::isfinite(weightAt(static_cast<std::uint32_t>(c + 1)));
  const bool west = std::isfinite(weightAt(static_cast<std::uint32_t>(c - 1)));
  const bool north = std::isfinite(weightAt(static_cast<std::uint32_t>(c + pw)));
  const bool south = std::isfinite(weightAt(static_cast<std::uint32_t>(c - pw)));
  constexpr double kDiag = std::numbers::sqrt2;
  step(c + 1, 1.0);
  step(c - 1, 1.0);
  step(c + pw, 1.0);
  step(c - pw, 1.0);
  // The diagonal from a neighbour n = p + d needs the cells p + d.x and p + d.y, the same two the
  // step from n to p needs.
  if (corner_cutting_ || (east && north)) step(c + 1 + pw, kDiag);
  if (corner_cutting_ || (west && north)) step(c - 1 + pw, kDiag);
  if (corner_cutting_ || (east && south)) step(c + 1 - pw, kDiag);
  if (corner_cutting_ || (west && south)) step(c - 1 - pw, kDiag);
  return best;
}

std::size_t GridDijkstra::updateWeights(WeightFunction weight,
                                        const std::vector<std::uint32_t>& maybe_changed) {
  return updateWeights(rowsOf(std::move(weight)), maybe_changed);
}

std::size_t GridDijkstra::updateWeights(RowWeightFunction weights,
                                        const std::vector<std::uint32_t>& maybe_changed) {
  owned_weights_.clear();
  weights_ = std::move(weights);
  const auto pw = static_cast<std::ptrdiff_t>(width_ + 2);
  const std::array<std::ptrdiff_t, 8> around{1, -1, pw, -pw, 1 + pw, -1 + pw, 1 - pw, -1 - pw};
  const auto neighbour = [](std::uint32_t p, std::ptrdiff_t d) {
    return static_cast<std::uint32_t>(static_cast<std::ptrdiff_t>(p) + d);
  };
  // The settled cells a changed weight may have reached: the changed cells and their neighbours
  // (every step into them, and the diagonals their blocking allows or forbids), in order of value.
  // Those not settled get their values again below (a cell opened next to settled ones is
  // reached from them, as a new search would).
  std::vector<Entry> candidates;
  std::vector<std::uint32_t> again;
  if (maybe_changed.empty()) return 0;
  // Each settled cell is listed once, not once per changed neighbour (a patch's cells are each
  // other's neighbours): marks over the padded indices the changed cells and their neighbours span.
  // (A repeat would be a no-op when popped, and cells of equal value do not depend on each other.)
  const auto [lowest, highest] = std::minmax_element(maybe_changed.begin(), maybe_changed.end());
  const std::uint32_t first = *lowest - static_cast<std::uint32_t>(pw + 1);
  std::vector<std::uint8_t> listed(*highest - first + static_cast<std::uint32_t>(pw + 2), 0);
  const auto candidate = [&](std::uint32_t n) {
    std::uint8_t& mark = listed[n - first];
    if (mark != 0) return;
    mark = 1;
    candidates.push_back({cells_[n].g, n});
  };
  // The new weights are asked for a run of consecutive cells of a row at a time (the list is
  // sorted). Only weights asked for before: one never asked for was never part of a step (the
  // search asks the new function later), and the border's never change (a caller may list its
  // cells all the same).
  const auto upw = static_cast<std::uint32_t>(pw);
  const auto wanted = [&](std::uint32_t p) {
    const std::uint32_t i = p % upw;
    const std::uint32_t j = p / upw;
    return i >= 1 && i <= static_cast<std::uint32_t>(width_) && j >= 1 &&
           j <= static_cast<std::uint32_t>(height_) && cells_[p].w != 0.0F;
  };
  std::vector<float> fresh;
  for (std::size_t k = 0; k < maybe_changed.size();) {
    const std::uint32_t p0 = maybe_changed[k];
    if (!wanted(p0)) {
      ++k;
      continue;
    }
    std::size_t end = k + 1;
    while (end < maybe_changed.size() && maybe_changed[end] == maybe_changed[end - 1] + 1 &&
           wanted(maybe_changed[end]))
      ++end;
    const int run = static_cast<int>(end - k);
    k = end;
    const int i0 = static_cast<int>(p0 % upw) - 1;
    const int j = static_cast<int>(p0 / upw) - 1;
    fresh.assign(static_cast<std::size_t>(run), kInfinity);
    weights_(i0, j, run, fresh.data());
    for (int r = 0; r < run; ++r) {
      const std::uint32_t p = p0 + static_cast<std::uint32_t>(r);
      Cell& c = cells_[p];
      const float now = fresh[static_cast<std::size_t>(r)];
      if (now == c.w) continue;
      c.w = now;
      (settled(p) ? candidate(p) : again.push_back(p));
      for (const auto d : around) {
        const std::uint32_t n = neighbour(p, d);
        (settled(n) ? candidate(n) : again.push_back(n));
      }
    }
  }
  if (candidates.empty() && again.empty()) return 0;
  // A queued cell that a fallen weight improved after it was settled still has settled cells
  // above it whose values came from its old one (the search would improve them from its new one):
  // its value is recomputed below and may rise, so those are candidates too.
  for (const Entry& e : heap_) {
    // Without an improvement every queued key is at least the highest settled value.
    if (!(e.key < max_settled_) || settled(e.cell) || e.key != g(e.cell)) continue;
    for (const auto d : around) {
      const std::uint32_t n = neighbour(e.cell, d);
      if (settled(n) && cells_[n].g > e.key) candidates.push_back({cells_[n].g, n});
    }
  }
  // Taken lowest value first: the listed ones sorted once, those found on the way from a heap.
  // (The order among equal values does not matter: a step costs more than nothing, so cells of
  // equal value neither support nor list each other.)
  std::sort(candidates.begin(), candidates.end(),
            [](const Entry& a, const Entry& b) { return a.key < b.key; });
  std::vector<Entry> found;
  std::size_t next = 0;
  // Each candidate, lowest value first, keeps its value when a settled neighbour still gives it
  // exactly (the same sum as before: those below it are decided already); a source keeps 0 while
  // it is open. One that no longer is unsettles, and the settled cells above it that it may have
  // given their values become candidates. One that a neighbour now gives less is improved: queued
  // at the lower value, from where the search improves the cells above it (relax).
  std::size_t touched = 0;
  while (next < candidates.size() || !found.empty()) {
    Entry e{};
    if (!found.empty() && (next == candidates.size() || found.front().key < candidates[next].key)) {
      std::pop_heap(found.begin(), found.end(), std::greater<>());
      e = found.back();
      found.pop_back();
    } else {
      e = candidates[next++];
    }
    if (!settled(e.cell) || cells_[e.cell].g != e.key) continue;  // decided already
    Cell& c = cells_[e.cell];
    const bool source = c.g == 0.0 && std::isfinite(c.w);
    const double best = source ? 0.0 : support(e.cell);
    if (best == c.g) continue;
    ++touched;
    if (best < c.g) {
      c.g = best;
      c.stamp = 2 * epoch_;
      push(best, e.cell);
      continue;
    }
    c.stamp = 0;
    again.push_back(e.cell);
    for (const auto d : around) {
      const std::uint32_t n = neighbour(e.cell, d);
      if (settled(n)) {
        if (cells_[n].g > e.key) {
          found.push_back({cells_[n].g, n});
          std::push_heap(found.begin(), found.end(), std::greater<>());
        }
      } else {
        again.push_back(n);  // its queued value may have come from this one
      }
    }
  }
  // The cells not settled that lost a value or may have had it from one unsettled above take the
  // least their settled neighbours give; the other queued values still hold. (A queue entry whose
  // key is not its cell's value is out of date.)
  for (const auto p : again) cells_[p].stamp = 0;
  for (const auto p : again) {
    if (cells_[p].stamp == 2 * epoch_) continue;  // listed twice
    const double best = support(p);
    if (std::isfinite(best)) {
      cells_[p].g = best;
      cells_[p].stamp = 2 * epoch_;
      push(best, p);
    }
  }
  return touched;
}

}  // namespace tseasl
