#pragma once
// 8-connected Dijkstra on a grid, from one or more sources, by default without corner cutting (a
// diagonal step needs both orthogonal neighbours open, Moving AI's rule; a planner heuristic that
// must stay below continuous motions allows it). A step between cells a and b of length L (one or
// sqrt(2) cells) costs L * (w[a] + w[b]) / 2, where w is a per-cell weight (for the planner's
// heuristic: seconds per metre, 1 / speed; +inf blocks the cell). With w = 1 everywhere the
// values are exact octile distances (Moving AI's cost model).
//
// The search is lazy and resumable: value(c) expands only until c is settled, so a planner that
// asks for the heuristic near the start pays only for that part of the grid.

#include <cstdint>
#include <limits>
#include <vector>

namespace tseasl {

class GridDijkstra {
 public:
  static constexpr float kInfinity = std::numeric_limits<float>::infinity();

  /// Starts a new search on a width x height grid with per-cell weights (cell length included:
  /// pass metres-per-cell x seconds-per-metre to get seconds). Reuses memory between calls.
  void reset(int width, int height, const std::vector<float>& weights, bool allow_corner_cutting = false);
  /// Adds a source with value 0 (call after reset, before value()).
  void addSource(int i, int j);
  /// The exact cost from the nearest source to cell (i, j), expanding as needed; +infinity if
  /// unreachable or outside the grid. Accumulated in double precision (float drifts by more than
  /// Moving AI's tolerance over 1,000-cell paths).
  double value(int i, int j);
  /// Settles every reachable cell.
  void expandAll();

  [[nodiscard]] std::uint64_t expansions() const { return expansions_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }

 private:
  struct Entry {
    double key;
    std::uint32_t cell;
    bool operator>(const Entry& o) const { return key > o.key; }
  };
  void expandUntil(std::uint32_t target);
  void relax(std::uint32_t from, double g);

  // The grid is stored with a one-cell border of blocked cells, so relax() needs no bounds
  // checks: padded index = (j + 1) * (width + 2) + (i + 1).
  [[nodiscard]] std::uint32_t padded(int i, int j) const {
    return static_cast<std::uint32_t>((j + 1) * (width_ + 2) + (i + 1));
  }
  int width_ = 0;
  int height_ = 0;
  std::vector<float> weights_;
  std::vector<double> g_;
  std::vector<std::uint8_t> settled_;
  std::vector<Entry> heap_;
  std::uint64_t expansions_ = 0;
  bool corner_cutting_ = false;
};

}  // namespace tseasl
