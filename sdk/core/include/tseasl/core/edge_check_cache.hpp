#pragma once
// The collision results of a lattice's edges kept across a context's plans (LatticeMapData's
// motionBlocked, the largest single cost of a search after ARA* itself). A robot's next cycle
// plans on a map that a patch changed here and there and searches mostly the states the last
// cycle searched: an edge whose reach no change touched is blocked or free as it was, so only the
// edges near a change are checked again. Exact: a kept result is the one a new check would give.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/zero_paged.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace tseasl {

class EdgeCheckCache {
 public:
  /// Cells per side of the tiles changes are tracked in.
  static constexpr int kTile = 8;
  /// Above this many bytes of records, the next plan starts from released pages (the bound on
  /// what a long-lived context keeps).
  static constexpr std::size_t kKeptRecordBytes = std::size_t{32} << 20;
  /// What the state ids and edge numbers mean (a lattice's geometry on the grid, say): results
  /// are kept only for the same layout.
  using Layout = std::array<std::int64_t, 5>;

  /// The map the next checks read (its cells under `policy`: a check depends on which cells are
  /// lethal). Against the last one: a map of the same grid marks the tiles whose lethal cells
  /// changed; any other map forgets every result.
  void onMap(std::shared_ptr<const CostMap> map, const UnknownCellPolicy& policy);
  /// Before a plan: results for `states` source states of `slots` edges each, whose checks read
  /// cells up to `reach` cells from their source cell, in `layout`. A different layout, state
  /// or slot count or reach forgets every result, and that plan keeps none (the next one on
  /// the same layout starts). `enabled` false: nothing is kept or answered.
  void prepare(std::size_t states, int slots, int reach, const Layout& layout, bool enabled = true);

  /// The kept result of edge `slot` of state `s`, whose source cell is `source`: -1 unknown, 0
  /// free, 1 blocked.
  [[nodiscard]] int lookup(std::uint32_t s, int slot, CellIndex source) const {
    if (!enabled_) return -1;
    const std::uint64_t* r = record(s);
    if (r[0] < dirtySince(source)) return -1;
    const auto word = static_cast<std::size_t>(slot / 64);
    const std::uint64_t bit = std::uint64_t{1} << (slot % 64);
    if ((r[1 + word] & bit) == 0) return -1;
    return (r[1 + words_ + word] & bit) != 0 ? 1 : 0;
  }
  void store(std::uint32_t s, int slot, CellIndex source, bool blocked) {
    if (!enabled_) return;
    std::uint64_t* r = record(s);
    if (r[0] < dirtySince(source)) std::fill(r + 1, r + 1 + 2 * words_, std::uint64_t{0});
    const auto word = static_cast<std::size_t>(slot / 64);
    const std::uint64_t bit = std::uint64_t{1} << (slot % 64);
    r[1 + word] |= bit;
    if (blocked) r[1 + words_ + word] |= bit;
    r[0] = epoch_;
  }
  /// Bytes in memory (records touched, tile marks; not the map it holds on to).
  [[nodiscard]] std::size_t residentBytes() const {
    return records_.residentBytes() + (tile_dirty_.capacity() + changed_.capacity()) * sizeof(std::uint32_t);
  }
  /// Plans since the last change of grid, layout or reach (1 right after one).
  [[nodiscard]] std::uint32_t epoch() const { return epoch_; }

 private:
  // A record per state: the epoch as of which its bits hold, then `words_` words of "known" bits
  // and `words_` of "blocked" bits, one per edge.
  [[nodiscard]] std::uint64_t* record(std::uint32_t s) { return records_.data() + s * stride_; }
  [[nodiscard]] const std::uint64_t* record(std::uint32_t s) const { return records_.data() + s * stride_; }
  [[nodiscard]] std::uint32_t dirtySince(CellIndex c) const {
    return tile_dirty_[static_cast<std::size_t>(c.j / kTile) * static_cast<std::size_t>(tiles_x_) +
                       static_cast<std::size_t>(c.i / kTile)];
  }
  void forget();

  std::shared_ptr<const CostMap> map_;
  UnknownCellPolicy policy_;
  ZeroPagedArray<std::uint64_t> records_;
  std::size_t words_ = 0;
  std::size_t stride_ = 0;
  /// Per tile: the epoch from which results with a source cell in it hold (that of the first plan
  /// after the last change within reach of it).
  std::vector<std::uint32_t> tile_dirty_;
  /// Tiles whose lethal cells changed since the last prepare (dilated there by the reach).
  std::vector<std::uint32_t> changed_;
  int tiles_x_ = 0;
  int tiles_y_ = 0;
  std::size_t states_ = 0;
  int slots_ = 0;
  int reach_ = -1;
  Layout layout_{};
  std::uint32_t epoch_ = 1;
  bool enabled_ = false;
  bool forget_ = true;
};

}  // namespace tseasl
