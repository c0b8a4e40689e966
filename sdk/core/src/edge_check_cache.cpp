#include "tseasl/core/edge_check_cache.hpp"

#include <algorithm>
#include <array>

namespace tseasl {

namespace {

bool sameGrid(const GridInfo& a, const GridInfo& b) {
  return a.width == b.width && a.height == b.height && a.resolution == b.resolution &&
         a.origin_x == b.origin_x && a.origin_y == b.origin_y;
}

}  // namespace

void EdgeCheckCache::onMap(std::shared_ptr<const CostMap> map, const UnknownCellPolicy& policy) {
  if (map == map_) return;
  const bool comparable = map_ && map && sameGrid(map_->info(), map->info()) && policy.kind == policy_.kind &&
                          policy.cost == policy_.cost;
  if (!comparable) {
    forget_ = true;
  } else if (!forget_) {
    std::array<bool, 256> lethal{};
    for (std::size_t v = 0; v < lethal.size(); ++v)
      lethal[v] = policy.effective(static_cast<std::uint8_t>(v)) == cost::kLethal;
    const int w = map->width();
    const int h = map->height();
    const std::uint8_t* before = map_->cells().data();
    const std::uint8_t* after = map->cells().data();
    for (int j = 0; j < h; ++j) {
      const std::size_t row = static_cast<std::size_t>(j) * static_cast<std::size_t>(w);
      std::uint32_t* tiles =
          changed_.data() + static_cast<std::size_t>(j / kTile) * static_cast<std::size_t>(tiles_x_);
      for (int i = 0; i < w; ++i) {
        const std::uint8_t a = before[row + static_cast<std::size_t>(i)];
        const std::uint8_t b = after[row + static_cast<std::size_t>(i)];
        if (a != b && lethal[a] != lethal[b]) tiles[i / kTile] = 1;
      }
    }
  }
  map_ = std::move(map);
  policy_ = policy;
}

void EdgeCheckCache::forget() {
  words_ = (static_cast<std::size_t>(slots_) + 63) / 64;
  stride_ = 1 + 2 * words_;
  if (records_.size() != states_ * stride_) {
    records_.resize(states_ * stride_);
  } else {
    records_.clear();
  }
  tiles_x_ = map_ ? (map_->width() + kTile - 1) / kTile : 0;
  tiles_y_ = map_ ? (map_->height() + kTile - 1) / kTile : 0;
  const std::size_t tiles = static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_);
  tile_dirty_.assign(tiles, 0);
  changed_.assign(tiles, 0);
  epoch_ = 1;
  forget_ = false;
}

void EdgeCheckCache::prepare(std::size_t states, int slots, int reach, const Layout& layout, bool enabled) {
  enabled_ = enabled && map_ != nullptr;
  if (!enabled_) {
    // Nothing kept while off: the next plan that turns it on starts afresh.
    forget_ = true;
    return;
  }
  if (forget_ || states != states_ || slots != slots_ || reach != reach_ || layout != layout_ ||
      epoch_ >= 0xfffffff0U || records_.residentBytes() > kKeptRecordBytes) {
    states_ = states;
    slots_ = slots;
    reach_ = reach;
    layout_ = layout;
    forget();
    // The first plan keeps nothing: a context that plans once (a Plan call, `tseasl plan`) would
    // pay for the records' first touches (about a tenth of such a plan) for nothing. The next plan
    // on this grid starts keeping.
    enabled_ = false;
    return;
  }
  ++epoch_;
  // A changed cell affects the results of source cells within `reach` of it: those in the tiles
  // within ceil(reach / kTile) of its tile.
  const int d = (reach_ + kTile - 1) / kTile;
  for (int tj = 0; tj < tiles_y_; ++tj) {
    for (int ti = 0; ti < tiles_x_; ++ti) {
      if (changed_[static_cast<std::size_t>(tj) * static_cast<std::size_t>(tiles_x_) +
                   static_cast<std::size_t>(ti)] == 0)
        continue;
      for (int y = std::max(0, tj - d); y <= std::min(tiles_y_ - 1, tj + d); ++y)
        for (int x = std::max(0, ti - d); x <= std::min(tiles_x_ - 1, ti + d); ++x)
          tile_dirty_[static_cast<std::size_t>(y) * static_cast<std::size_t>(tiles_x_) +
                      static_cast<std::size_t>(x)] = epoch_;
    }
  }
  std::fill(changed_.begin(), changed_.end(), 0);
}

}  // namespace tseasl
