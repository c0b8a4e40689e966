#include "tseasl/warthog/grid_conversion.hpp"

#include "tseasl/core/error.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace tseasl::warthog {

std::uint8_t occupancyToCost(std::int8_t value) {
  if (value == -1) return cost::kUnknown;
  if (value < 0 || value > 100)
    throw Error("data: occupancy " + std::to_string(value) + " is outside -1..100");
  if (value == 0) return cost::kFree;
  if (value == 100) return cost::kLethal;
  if (value == 99) return cost::kInscribed;
  return static_cast<std::uint8_t>(1 + std::lround((value - 1) * 251.0 / 97.0));  // 1..98 onto 1..252
}

CostMap fromGrid(const GridData& g) {
  if (std::abs(g.origin_yaw) > 1e-6) {
    throw Error("info.origin.orientation: a rotated grid origin is not supported (yaw " +
                std::to_string(g.origin_yaw) + " rad)");
  }
  GridInfo info;
  info.resolution = g.resolution;
  info.width = static_cast<int>(g.width);
  info.height = static_cast<int>(g.height);
  info.origin_x = g.origin_x;
  info.origin_y = g.origin_y;
  info.frame_id = g.frame;
  if (const std::string problem = info.validate(); !problem.empty()) throw Error("info: " + problem);
  if (g.data.size() != info.cellCount()) {
    throw Error("data: " + std::to_string(g.data.size()) +
                " cells, width * height = " + std::to_string(info.cellCount()));
  }
  std::vector<std::uint8_t> cells(g.data.size());
  for (std::size_t k = 0; k < cells.size(); ++k) cells[k] = occupancyToCost(g.data[k]);
  return CostMap(std::move(info), std::move(cells));
}

MapPatch fromGridUpdate(const GridUpdateData& u, const GridInfo& info) {
  if (u.x < 0 || u.y < 0 || u.width == 0 || u.height == 0 ||
      static_cast<std::int64_t>(u.x) + u.width > info.width ||
      static_cast<std::int64_t>(u.y) + u.height > info.height) {
    throw Error("update: block at (" + std::to_string(u.x) + ", " + std::to_string(u.y) + ") of " +
                std::to_string(u.width) + " x " + std::to_string(u.height) + " does not fit the " +
                std::to_string(info.width) + " x " + std::to_string(info.height) + " grid");
  }
  const std::size_t n = std::size_t{u.width} * u.height;
  if (u.data.size() != n) {
    throw Error("update.data: " + std::to_string(u.data.size()) +
                " cells, width * height = " + std::to_string(n));
  }
  MapPatch p;
  p.x = u.x;
  p.y = u.y;
  p.width = static_cast<int>(u.width);
  p.height = static_cast<int>(u.height);
  p.cells.resize(n);
  for (std::size_t k = 0; k < n; ++k) p.cells[k] = occupancyToCost(u.data[k]);
  return p;
}

std::vector<float> elevationFromImage(const ImageData& m, const GridInfo& info) {
  if (m.encoding != "32FC1")
    throw Error("encoding: '" + m.encoding + "', expected 32FC1 (metres, NaN unknown)");
  if (static_cast<int>(m.width) != info.width || static_cast<int>(m.height) != info.height) {
    throw Error("width, height: " + std::to_string(m.width) + " x " + std::to_string(m.height) +
                ", the cost map is " + std::to_string(info.width) + " x " + std::to_string(info.height));
  }
  const std::size_t row = std::size_t{m.width} * 4;
  if (m.step < row)
    throw Error("step: " + std::to_string(m.step) + " bytes, a row needs " + std::to_string(row));
  if (m.data.size() < std::size_t{m.step} * m.height) {
    throw Error("data: " + std::to_string(m.data.size()) +
                " bytes, step * height = " + std::to_string(std::size_t{m.step} * m.height));
  }
  const bool swap = m.bigendian != (std::endian::native == std::endian::big);
  std::vector<float> z(info.cellCount());
  for (std::uint32_t r = 0; r < m.height; ++r) {
    for (std::uint32_t c = 0; c < m.width; ++c) {
      std::array<std::uint8_t, 4> b{};
      std::memcpy(b.data(), m.data.data() + std::size_t{r} * m.step + std::size_t{c} * 4, 4);
      if (swap) std::reverse(b.begin(), b.end());
      float v = 0.0F;
      std::memcpy(&v, b.data(), 4);
      if (!std::isnan(v) && !(std::abs(v) <= 20000.0F)) {
        throw Error("data: pixel (" + std::to_string(c) + ", " + std::to_string(r) + ") is " +
                    std::to_string(v) + ": NaN (unknown) or finite within +-20000 m");
      }
      z[std::size_t{r} * m.width + c] = v;
    }
  }
  return z;
}

std::vector<PathPoint> toPathPoints(const Trajectory& t) {
  std::vector<PathPoint> out;
  out.reserve(t.size());
  for (const auto& p : t.points)
    out.push_back({p.x, p.y, p.yaw, p.kappa, p.v, p.t, p.omega, p.roll, p.pitch});
  return out;
}

}  // namespace tseasl::warthog

namespace tseasl::warthog {

bool RegionalMap::cover(const std::vector<Vec2>& points, const GridInfo& local) {
  const double r = local.resolution;
  double x0 = local.origin_x, y0 = local.origin_y;
  double x1 = local.origin_x + local.widthMetres(), y1 = local.origin_y + local.heightMetres();
  for (const auto& p : points) {
    x0 = std::min(x0, p.x() - margin_);
    y0 = std::min(y0, p.y() - margin_);
    x1 = std::max(x1, p.x() + margin_);
    y1 = std::max(y1, p.y() + margin_);
  }
  if (map_ && std::abs(map_->resolution() - r) < 1e-9 && map_->info().frame_id == local.frame_id) {
    const auto& g = map_->info();
    if (x0 >= g.origin_x - 1e-9 && y0 >= g.origin_y - 1e-9 && x1 <= g.origin_x + g.widthMetres() + 1e-9 &&
        y1 <= g.origin_y + g.heightMetres() + 1e-9) {
      return false;  // already covered
    }
    // Grow: keep what is known.
    x0 = std::min(x0, g.origin_x);
    y0 = std::min(y0, g.origin_y);
    x1 = std::max(x1, g.origin_x + g.widthMetres());
    y1 = std::max(y1, g.origin_y + g.heightMetres());
  }
  // Snap to the window's cell lattice, so that windows paste cell for cell.
  const double ox = local.origin_x + std::floor((x0 - local.origin_x) / r) * r;
  const double oy = local.origin_y + std::floor((y0 - local.origin_y) / r) * r;
  GridInfo info;
  info.resolution = r;
  info.origin_x = ox;
  info.origin_y = oy;
  info.width = static_cast<int>(std::ceil((x1 - ox) / r - 1e-9));
  info.height = static_cast<int>(std::ceil((y1 - oy) / r - 1e-9));
  info.frame_id = local.frame_id;
  CostMap grown(info, cost::kUnknown);
  if (map_) {
    const auto& old = *map_;
    const int di = static_cast<int>(std::lround((old.info().origin_x - ox) / r));
    const int dj = static_cast<int>(std::lround((old.info().origin_y - oy) / r));
    if (old.hasElevation()) {
      grown.setElevation(std::vector<float>(grown.cells().size(), std::numeric_limits<float>::quiet_NaN()));
    }
    for (int j = 0; j < old.height(); ++j) {
      for (int i = 0; i < old.width(); ++i) {
        if (!grown.inBounds(i + di, j + dj)) continue;
        grown.set(i + di, j + dj, old.at(i, j));
        if (old.hasElevation())
          grown.mutableElevation()[grown.index(i + di, j + dj)] = old.elevationAtCell(i, j);
      }
    }
  }
  map_ = std::move(grown);
  return true;
}

std::optional<MapPatch> RegionalMap::write(const GridInfo& local, int x0, int y0, int w, int h,
                                           const std::function<std::uint8_t(int, int)>& value,
                                           const std::function<float(int, int)>& z) {
  if (!map_) return std::nullopt;
  if (z && !map_->hasElevation()) {
    map_->setElevation(std::vector<float>(map_->cells().size(), std::numeric_limits<float>::quiet_NaN()));
  }
  const double r = map_->resolution();
  if (std::abs(local.resolution - r) > 1e-9)
    throw Error("info.resolution: the cost map's resolution changed");
  const int di = static_cast<int>(std::lround((local.origin_x - map_->info().origin_x) / r));
  const int dj = static_cast<int>(std::lround((local.origin_y - map_->info().origin_y) / r));
  int lo_i = map_->width(), lo_j = map_->height(), hi_i = -1, hi_j = -1;
  for (int j = y0; j < y0 + h; ++j) {
    for (int i = x0; i < x0 + w; ++i) {
      const int gi = i + di, gj = j + dj;
      if (!map_->inBounds(gi, gj)) continue;
      bool changed = false;
      if (value) {
        const std::uint8_t v = value(i - x0, j - y0);
        if (v != cost::kUnknown && map_->at(gi, gj) != v) {  // unknown cells never erase what was seen
          map_->set(gi, gj, v);
          changed = true;
        }
      }
      if (z) {
        const float e = z(i - x0, j - y0);
        float& known = map_->mutableElevation()[map_->index(gi, gj)];
        if (!std::isnan(e) && !(known == e)) {
          known = e;
          changed = true;
        }
      }
      if (!changed) continue;
      lo_i = std::min(lo_i, gi);
      lo_j = std::min(lo_j, gj);
      hi_i = std::max(hi_i, gi);
      hi_j = std::max(hi_j, gj);
    }
  }
  if (hi_i < 0) return std::nullopt;
  return map_->extractPatch(lo_i, lo_j, hi_i - lo_i + 1, hi_j - lo_j + 1);
}

std::optional<MapPatch> RegionalMap::paste(const CostMap& local) {
  return write(local.info(), 0, 0, local.width(), local.height(),
               [&](int i, int j) { return local.at(i, j); });
}

std::optional<MapPatch> RegionalMap::pasteElevation(const GridInfo& local, const std::vector<float>& z) {
  if (z.size() != local.cellCount()) throw Error("elevation: does not match the cost map");
  return write(local, 0, 0, local.width, local.height, {}, [&](int i, int j) {
    return z[static_cast<std::size_t>(j) * static_cast<std::size_t>(local.width) +
             static_cast<std::size_t>(i)];
  });
}

std::optional<MapPatch> RegionalMap::pastePatch(const GridInfo& local, const MapPatch& p) {
  return write(local, p.x, p.y, p.width, p.height, [&](int i, int j) {
    return p
        .cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(p.width) + static_cast<std::size_t>(i)];
  });
}

}  // namespace tseasl::warthog
