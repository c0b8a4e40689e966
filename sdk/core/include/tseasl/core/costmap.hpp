#pragma once
// Cost maps with costmap_2d's cell semantics: u8 cells, 0 free, 1-252 rising traversal cost,
// 253 inscribed, 254 lethal, 255 unknown. Row-major storage; cell (i, j) is column i, row j and
// covers [x0 + i r, x0 + (i + 1) r) x [y0 + j r, y0 + (j + 1) r), where (x0, y0) is the origin,
// the lower-left corner of cell (0, 0).

#include "tseasl/core/types.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tseasl {

namespace cost {
inline constexpr std::uint8_t kFree = 0;
inline constexpr std::uint8_t kMaxTraversable = 252;
inline constexpr std::uint8_t kInscribed = 253;
inline constexpr std::uint8_t kLethal = 254;
inline constexpr std::uint8_t kUnknown = 255;
}  // namespace cost

/// Geometry of a grid: resolution (m/cell), size in cells, origin of cell (0, 0)'s lower-left
/// corner in the frame `frame_id`.
struct GridInfo {
  double resolution = 0.0;
  int width = 0;
  int height = 0;
  double origin_x = 0.0;
  double origin_y = 0.0;
  std::string frame_id = "map";

  [[nodiscard]] std::size_t cellCount() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  [[nodiscard]] double widthMetres() const { return width * resolution; }
  [[nodiscard]] double heightMetres() const { return height * resolution; }
  /// The coarsest resolution (m per cell) a grid may have.
  static constexpr double kMaxResolution = 1000.0;
  /// How many cells from the frame's origin a grid may reach (its cells' indices in the frame
  /// fit in an int with room to spare).
  static constexpr double kMaxCellIndex = 1 << 30;
  /// Empty string when the geometry is usable, otherwise what is wrong with it.
  [[nodiscard]] std::string validate() const;
  friend bool operator==(const GridInfo&, const GridInfo&) = default;
};

/// A rectangular block of cells to write into a map: lower-left cell (x, y), size w x h, cells
/// row-major (row 0 is the patch's lowest row). `elevation`, when not empty, holds the block's
/// ground elevation the same way (metres, NaN unknown); empty leaves the map's elevation alone.
struct MapPatch {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> cells;
  std::vector<float> elevation = {};
};

class CostMap {
 public:
  CostMap() = default;
  /// A map of the given geometry with every cell set to `fill`. Throws Error on bad geometry.
  explicit CostMap(GridInfo info, std::uint8_t fill = cost::kFree);
  /// A map with the given cells (row-major, info.cellCount() of them). Throws Error otherwise.
  CostMap(GridInfo info, std::vector<std::uint8_t> cells);

  [[nodiscard]] const GridInfo& info() const { return info_; }
  [[nodiscard]] int width() const { return info_.width; }
  [[nodiscard]] int height() const { return info_.height; }
  [[nodiscard]] double resolution() const { return info_.resolution; }
  [[nodiscard]] const std::vector<std::uint8_t>& cells() const { return cells_; }

  /// The ground elevation layer: metres per cell (the height at the cell's centre), row-major like
  /// the cells, NaN where unknown; empty when the map has none (a flat-world 2D map).
  [[nodiscard]] bool hasElevation() const { return !elevation_.empty(); }
  [[nodiscard]] const std::vector<float>& elevation() const { return elevation_; }
  [[nodiscard]] std::vector<float>& mutableElevation() { return elevation_; }
  /// Sets the layer (width x height values) or, with an empty vector, removes it. Throws Error on
  /// a wrong count.
  void setElevation(std::vector<float> z);
  /// The elevation of cell (i, j); NaN without a layer.
  [[nodiscard]] float elevationAtCell(int i, int j) const;

  [[nodiscard]] bool inBounds(int i, int j) const {
    return i >= 0 && j >= 0 && i < info_.width && j < info_.height;
  }
  [[nodiscard]] std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(info_.width) + static_cast<std::size_t>(i);
  }
  [[nodiscard]] std::uint8_t at(int i, int j) const { return cells_[index(i, j)]; }
  void set(int i, int j, std::uint8_t v) { cells_[index(i, j)] = v; }

  /// The cell containing a world point (may be out of bounds).
  [[nodiscard]] CellIndex worldToCell(double x, double y) const;
  /// The world position of a cell's centre.
  [[nodiscard]] Vec2 cellCenter(int i, int j) const;
  [[nodiscard]] bool containsWorld(double x, double y) const;

  /// Writes a patch into the map (and its elevation, creating an unknown layer first when the map
  /// has none). Throws Error naming the problem when the patch does not fit or a count is wrong.
  void applyPatch(const MapPatch& patch);
  /// Extracts the block [x, x + w) x [y, y + h) (clipped by nothing: must lie inside the map),
  /// with its elevation when the map has a layer.
  [[nodiscard]] MapPatch extractPatch(int x, int y, int w, int h) const;

 private:
  GridInfo info_;
  std::vector<std::uint8_t> cells_;
  std::vector<float> elevation_;
};

/// How the planner treats unknown (255) cells: as a traversal cost (optimistic exploration, the
/// usual choice in partially observed maps) or as lethal.
struct UnknownCellPolicy {
  enum class Kind { kCost, kLethal };
  Kind kind = Kind::kCost;
  std::uint8_t cost = 0;  ///< cost an unknown cell is planned with when kind == kCost

  /// The cost a cell value is planned with under this policy.
  [[nodiscard]] std::uint8_t effective(std::uint8_t v) const {
    if (v != cost::kUnknown) return v;
    return kind == Kind::kLethal ? cost::kLethal : cost;
  }
  /// Parses "cost" / "free" / "lethal"; std::nullopt for anything else.
  static std::optional<Kind> parseKind(const std::string& s);
};

}  // namespace tseasl
