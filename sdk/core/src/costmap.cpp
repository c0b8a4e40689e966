#include "tseasl/core/costmap.hpp"

#include "tseasl/core/error.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace tseasl {

std::string GridInfo::validate() const {
  std::ostringstream out;
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    out << "resolution must be a positive finite number of metres per cell, got " << resolution;
  } else if (width <= 0 || height <= 0) {
    out << "width and height must be positive, got " << width << " x " << height;
  } else if (!std::isfinite(origin_x) || !std::isfinite(origin_y)) {
    out << "origin must be finite, got (" << origin_x << ", " << origin_y << ")";
  } else if (resolution > kMaxResolution) {
    out << "resolution must be at most " << kMaxResolution << " m per cell, got " << resolution;
  } else if (std::abs(origin_x) / resolution + width > kMaxCellIndex ||
             std::abs(origin_y) / resolution + height > kMaxCellIndex) {
    // Lattices anchored to the world count cells from the frame's origin, in an int.
    out << "origin (" << origin_x << ", " << origin_y << ") is over " << kMaxCellIndex
        << " cells from the frame's origin at " << resolution << " m per cell";
  }
  return out.str();
}

CostMap::CostMap(GridInfo info, std::uint8_t fill) : info_(std::move(info)) {
  if (auto problem = info_.validate(); !problem.empty()) throw Error("cost map: " + problem);
  cells_.assign(info_.cellCount(), fill);
}

CostMap::CostMap(GridInfo info, std::vector<std::uint8_t> cells)
    : info_(std::move(info)), cells_(std::move(cells)) {
  if (auto problem = info_.validate(); !problem.empty()) throw Error("cost map: " + problem);
  if (cells_.size() != info_.cellCount()) {
    std::ostringstream out;
    out << "cost map: cells has " << cells_.size() << " values, expected width x height = " << info_.width
        << " x " << info_.height << " = " << info_.cellCount();
    throw Error(out.str());
  }
}

CellIndex CostMap::worldToCell(double x, double y) const {
  const double fi = std::floor((x - info_.origin_x) / info_.resolution);
  const double fj = std::floor((y - info_.origin_y) / info_.resolution);
  constexpr double kLimit = static_cast<double>(std::numeric_limits<int>::max() / 2);
  auto clampToInt = [](double v) {
    if (!(v > -kLimit)) return static_cast<int>(-kLimit);
    if (!(v < kLimit)) return static_cast<int>(kLimit);
    return static_cast<int>(v);
  };
  return {clampToInt(fi), clampToInt(fj)};
}

Vec2 CostMap::cellCenter(int i, int j) const {
  return {info_.origin_x + (i + 0.5) * info_.resolution, info_.origin_y + (j + 0.5) * info_.resolution};
}

bool CostMap::containsWorld(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  const CellIndex c = worldToCell(x, y);
  return inBounds(c.i, c.j);
}

void CostMap::setElevation(std::vector<float> z) {
  if (!z.empty() && z.size() != cells_.size()) {
    std::ostringstream out;
    out << "cost map: elevation has " << z.size() << " values, expected width x height = " << info_.width
        << " x " << info_.height << " = " << cells_.size() << " (or none)";
    throw Error(out.str());
  }
  elevation_ = std::move(z);
}

float CostMap::elevationAtCell(int i, int j) const {
  return elevation_.empty() ? std::numeric_limits<float>::quiet_NaN() : elevation_[index(i, j)];
}

void CostMap::applyPatch(const MapPatch& patch) {
  std::ostringstream out;
  if (patch.width <= 0 || patch.height <= 0) {
    out << "map patch: width and height must be positive, got " << patch.width << " x " << patch.height;
  } else if (patch.x < 0 || patch.y < 0 || patch.x > info_.width - patch.width ||
             patch.y > info_.height - patch.height) {
    out << "map patch: block at (" << patch.x << ", " << patch.y << ") of " << patch.width << " x "
        << patch.height << " cells does not fit the " << info_.width << " x " << info_.height << " map";
  } else if (patch.cells.size() !=
             static_cast<std::size_t>(patch.width) * static_cast<std::size_t>(patch.height)) {
    out << "map patch: cells has " << patch.cells.size() << " values, expected " << patch.width << " x "
        << patch.height;
  } else if (!patch.elevation.empty() && patch.elevation.size() != patch.cells.size()) {
    out << "map patch: elevation has " << patch.elevation.size() << " values, expected " << patch.width
        << " x " << patch.height << " (or none)";
  }
  if (!out.str().empty()) throw Error(out.str());
  for (int r = 0; r < patch.height; ++r) {
    const auto src = patch.cells.begin() + static_cast<std::ptrdiff_t>(r) * patch.width;
    std::copy(src, src + patch.width,
              cells_.begin() + static_cast<std::ptrdiff_t>(index(patch.x, patch.y + r)));
  }
  if (patch.elevation.empty()) return;
  if (elevation_.empty()) elevation_.assign(cells_.size(), std::numeric_limits<float>::quiet_NaN());
  for (int r = 0; r < patch.height; ++r) {
    const auto src = patch.elevation.begin() + static_cast<std::ptrdiff_t>(r) * patch.width;
    std::copy(src, src + patch.width,
              elevation_.begin() + static_cast<std::ptrdiff_t>(index(patch.x, patch.y + r)));
  }
}

MapPatch CostMap::extractPatch(int x, int y, int w, int h) const {
  if (w <= 0 || h <= 0 || x < 0 || y < 0 || x > info_.width - w || y > info_.height - h) {
    throw Error("extractPatch: block outside the map");
  }
  MapPatch p{x, y, w, h, {}};
  p.cells.reserve(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int r = 0; r < h; ++r) {
    const auto src = cells_.begin() + static_cast<std::ptrdiff_t>(index(x, y + r));
    p.cells.insert(p.cells.end(), src, src + w);
  }
  if (!elevation_.empty()) {
    p.elevation.reserve(p.cells.size());
    for (int r = 0; r < h; ++r) {
      const auto src = elevation_.begin() + static_cast<std::ptrdiff_t>(index(x, y + r));
      p.elevation.insert(p.elevation.end(), src, src + w);
    }
  }
  return p;
}

std::optional<UnknownCellPolicy::Kind> UnknownCellPolicy::parseKind(const std::string& s) {
  if (s == "cost" || s == "free") return Kind::kCost;
  if (s == "lethal") return Kind::kLethal;
  return std::nullopt;
}

}  // namespace tseasl
