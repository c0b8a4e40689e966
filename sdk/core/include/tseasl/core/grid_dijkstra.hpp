#pragma once
// 8-connected Dijkstra on a grid, from one or more sources, by default without corner cutting (a
// diagonal step needs both orthogonal neighbours open, Moving AI's rule; a planner heuristic that
// must stay below continuous motions allows it). A step between cells a and b of length L (one or
// sqrt(2) cells) costs L * (w[a] + w[b]) / 2, where w is a per-cell weight (for the planner's
// heuristic: seconds per metre, 1 / speed; +inf blocks the cell). With w = 1 everywhere the
// values are exact octile distances (Moving AI's cost model).
//
// The search is lazy and resumable: value(c) expands only until c is settled, so a planner that
// asks for the heuristic near the start pays only for that part of the grid. The work of a search
// follows what it expands, not the grid's area:
//  - weights come from a function asked once per cell, when the search first reaches it;
//  - the per-cell records live in zero pages (ZeroPagedArray) and are told apart between searches
//    by a stamp, so reset() costs nothing per cell;
//  - a reset that says the weights are unchanged keeps those already asked for.

#include "tseasl/core/zero_paged.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace tseasl {

class GridDijkstra {
 public:
  static constexpr float kInfinity = std::numeric_limits<float>::infinity();
  /// The weight of cell (i, j) of the grid: positive, +infinity for a blocked cell.
  using WeightFunction = std::function<float(int i, int j)>;
  /// The weights of cells (i0 .. i0 + n - 1, j) into out[0 .. n - 1]: one call per few cells
  /// where the weights come from other per-cell data (the planner's heuristic).
  using RowWeightFunction = std::function<void(int i0, int j, int n, float* out)>;
  /// Cells whose weights one call of a RowWeightFunction gives (aligned on multiples of it).
  static constexpr int kWeightRow = 16;

  /// Starts a new search on a width x height grid with per-cell weights (cell length included:
  /// pass metres-per-cell x seconds-per-metre to get seconds).
  void reset(int width, int height, const std::vector<float>& weights, bool allow_corner_cutting = false);
  /// The same with weights asked for when the search reaches a cell. `same_weights`: the function
  /// gives what the last reset's gave (the same map), so the weights already asked for are kept.
  void reset(int width, int height, WeightFunction weight, bool allow_corner_cutting, bool same_weights);
  void reset(int width, int height, RowWeightFunction weights, bool allow_corner_cutting, bool same_weights);
  /// Adds a source with value 0 (call after reset, before value()).
  void addSource(int i, int j);
  /// The exact cost from the nearest source to cell (i, j), expanding as needed; +infinity if
  /// unreachable or outside the grid. Accumulated in double precision (float drifts by more than
  /// Moving AI's tolerance over 1,000-cell paths).
  double value(int i, int j);
  /// The weight of cell (i, j) (+infinity outside the grid).
  float weight(int i, int j) {
    if (i < 0 || j < 0 || i >= width_ || j >= height_) return kInfinity;
    return weightAt(padded(i, j));
  }
  /// A hint that value(i, j) is about to be asked (its record is fetched into the cache).
  void prefetch(int i, int j) const {
    if (i >= 0 && j >= 0 && i < width_ && j < height_) __builtin_prefetch(&cells_[padded(i, j)]);
  }
  /// Settles every reachable cell.
  void expandAll();
  /// Asked every kInterruptEvery cells value() settles: when it says stop, value() answers the
  /// least key it has queued instead, a lower bound of the cell's value (a search that must stop
  /// by a deadline gets an admissible answer at once). Empty: never.
  void setInterrupt(std::function<bool()> interrupted) { interrupted_ = std::move(interrupted); }
  static constexpr std::uint64_t kInterruptEvery = 1024;

  /// Continues this search on new weights: `weight` now gives the weights, and `maybe_changed`
  /// holds every cell whose weight may differ from the last function's (more is allowed, less is
  /// not). Settled values that no changed weight reaches are kept: a settled cell near a change
  /// keeps its value when a settled neighbour still gives it exactly; one that lost its support
  /// is searched again, and so are the cells above it that it supported; one that a fallen weight
  /// improves is queued at its new value, and the search improves the cells above it as it goes
  /// (a value is final once no queued key is below it). The values are exactly a new search's
  /// (the same sums of the same steps). Returns the settled cells changed (0: the change reached
  /// nothing settled).
  std::size_t updateWeights(WeightFunction weight, const std::vector<std::uint32_t>& maybe_changed);
  std::size_t updateWeights(RowWeightFunction weights, const std::vector<std::uint32_t>& maybe_changed);
  /// The padded index updateWeights takes for cell (i, j).
  [[nodiscard]] std::uint32_t cellId(int i, int j) const { return padded(i, j); }

  [[nodiscard]] std::uint64_t expansions() const { return expansions_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  /// Bytes of per-cell records and queue in memory.
  [[nodiscard]] std::size_t scratchBytes() const {
    return cells_.residentBytes() + heap_.capacity() * sizeof(Entry);
  }
  /// Above this many bytes of records, a reset starts from released pages (see AraStar's).
  static constexpr std::size_t kKeptRecordBytes = std::size_t{32} << 20;

 private:
  struct Entry {
    double key;
    std::uint32_t cell;
    bool operator>(const Entry& o) const { return key > o.key; }
  };
  /// One record per padded cell: all zero means "weight not asked for, not reached".
  struct Cell {
    double g;             ///< valid when stamp >> 1 == epoch_
    float w;              ///< 0: not asked for yet
    std::uint32_t stamp;  ///< 2 epoch (reached) or 2 epoch + 1 (settled)
  };
  void startSearch(int width, int height, bool allow_corner_cutting, bool same_weights);
  void expandUntil(std::uint32_t target);
  void push(double key, std::uint32_t cell) {
    heap_.push_back({key, cell});
    std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
  }
  /// Drops the queue's front entries that are out of date (settled, or a lower value since).
  void dropStale();
  /// Settles the cell of a queue entry that is not out of date, and relaxes from it.
  void settle(const Entry& e);
  /// The least value a settled neighbour gives cell p with the current weights (+inf: none).
  [[nodiscard]] double support(std::uint32_t p);
  void relax(std::uint32_t from, double g);
  [[nodiscard]] float weightAt(std::uint32_t p) {
    Cell& c = cells_[p];
    if (c.w == 0.0F) askRow(p);
    return c.w;
  }
  /// Asks for the weights of p's row of kWeightRow cells, keeping those asked for already.
  void askRow(std::uint32_t p);
  static RowWeightFunction rowsOf(WeightFunction weight);
  [[nodiscard]] bool settled(std::uint32_t p) const { return cells_[p].stamp == 2 * epoch_ + 1; }
  [[nodiscard]] double g(std::uint32_t p) const {
    return cells_[p].stamp >> 1 == epoch_ ? cells_[p].g : std::numeric_limits<double>::infinity();
  }

  // The grid is indexed with a one-cell border of blocked cells, so relax() needs no bounds
  // checks: padded index = (j + 1) * (width + 2) + (i + 1).
  [[nodiscard]] std::uint32_t padded(int i, int j) const {
    return static_cast<std::uint32_t>((j + 1) * (width_ + 2) + (i + 1));
  }
  int width_ = 0;
  int height_ = 0;
  RowWeightFunction weights_;
  std::function<bool()> interrupted_;
  std::vector<float> owned_weights_;  ///< the vector reset's copy
  ZeroPagedArray<Cell> cells_;
  std::uint32_t epoch_ = 0;
  std::vector<Entry> heap_;
  double max_settled_ = 0.0;  ///< the highest value settled in this search (for updateWeights)
  std::uint64_t expansions_ = 0;
  bool corner_cutting_ = false;
};

}  // namespace tseasl
