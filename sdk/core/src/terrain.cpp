#include "tseasl/core/terrain.hpp"

#include "tseasl/core/error.hpp"

#include <yaml-cpp/yaml.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>

namespace tseasl {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Bilinear between cell centres of a grid (`z` row-major from the lowest row); within half a cell
/// of the grid's edge the edge cells' values extend outwards.
double bilinear(const GridInfo& info, const std::vector<float>& z, double x, double y) {
  if (z.empty() || !std::isfinite(x) || !std::isfinite(y)) return kNaN;
  const double u = (x - info.origin_x) / info.resolution;
  const double v = (y - info.origin_y) / info.resolution;
  if (u < 0.0 || v < 0.0 || u >= info.width || v >= info.height) return kNaN;
  const double cu = std::clamp(u - 0.5, 0.0, static_cast<double>(info.width - 1));
  const double cv = std::clamp(v - 0.5, 0.0, static_cast<double>(info.height - 1));
  const int i0 = std::min(static_cast<int>(cu), info.width - 1);
  const int j0 = std::min(static_cast<int>(cv), info.height - 1);
  const int i1 = std::min(i0 + 1, info.width - 1);
  const int j1 = std::min(j0 + 1, info.height - 1);
  const double fu = cu - i0;
  const double fv = cv - j0;
  const auto at = [&](int i, int j) {
    return static_cast<double>(
        z[static_cast<std::size_t>(j) * static_cast<std::size_t>(info.width) + static_cast<std::size_t>(i)]);
  };
  const double z00 = at(i0, j0), z10 = at(i1, j0), z01 = at(i0, j1), z11 = at(i1, j1);
  return (1.0 - fv) * ((1.0 - fu) * z00 + fu * z10) + fv * ((1.0 - fu) * z01 + fu * z11);  // NaN spreads
}

}  // namespace

double elevationAt(const CostMap& map, double x, double y) {
  return bilinear(map.info(), map.elevation(), x, y);
}

std::array<Vec2, 4> contactPoints(const RobotModel& robot) {
  const double hx = 0.5 * robot.terrain.wheelbase;
  const double hy = 0.5 * robot.terrain.track;
  return {Vec2{hx, hy}, Vec2{hx, -hy}, Vec2{-hx, hy}, Vec2{-hx, -hy}};
}

Attitude attitudeFromContacts(double z_fl, double z_fr, double z_rl, double z_rr, const RobotModel& robot) {
  Attitude a;
  if (!std::isfinite(z_fl) || !std::isfinite(z_fr) || !std::isfinite(z_rl) || !std::isfinite(z_rr)) return a;
  // The least-squares plane z = z0 + b x + c y through a rectangle's corners.
  const double b = ((z_fl + z_fr) - (z_rl + z_rr)) / (2.0 * robot.terrain.wheelbase);
  const double c = ((z_fl + z_rl) - (z_fr + z_rr)) / (2.0 * robot.terrain.track);
  // The body's z axis is the plane's normal (-b, -c, 1) / k; with R = Ry(pitch) Rx(roll) that
  // gives roll = asin(c / k) and pitch = -atan(b).
  a.roll = std::asin(c / std::sqrt(1.0 + b * b + c * c));
  a.pitch = -std::atan(b);
  a.known = true;
  return a;
}

Attitude attitudeAt(const CostMap& map, const Pose2& pose, const RobotModel& robot) {
  if (!map.hasElevation()) return {};
  const double c = std::cos(pose.yaw);
  const double s = std::sin(pose.yaw);
  std::array<double, 4> z{};
  const auto contacts = contactPoints(robot);
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec2& p = contacts[k];
    z[k] = elevationAt(map, pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y());
  }
  return attitudeFromContacts(z[0], z[1], z[2], z[3], robot);
}

AttitudeLimits::AttitudeLimits(const RobotModel& robot)
    : sin_max_roll(robot.sinMaxRoll()), tan_max_pitch(robot.tanMaxPitch()) {}

double attitudeUse(const Attitude& attitude, const RobotModel& robot) {
  if (!attitude.known) return 0.0;
  return std::max(std::abs(std::sin(attitude.roll)) / robot.sinMaxRoll(),
                  std::abs(std::tan(attitude.pitch)) / robot.tanMaxPitch());
}

double attitudeSpeedCap(const Attitude& attitude, const RobotModel& robot) {
  return speedCapForAttitudeUse(attitudeUse(attitude, robot), robot);
}

std::vector<float> slopeAngles(const CostMap& map, double baseline) {
  std::vector<float> out(map.cells().size(), std::numeric_limits<float>::quiet_NaN());
  if (!map.hasElevation()) return out;
  const auto& z = map.elevation();
  const int w = map.width();
  const int h = map.height();
  const double r = map.resolution();
  const int k = std::max(1, static_cast<int>(std::lround(baseline / r)));
  const auto value = [&](int i, int j) {
    return (i < 0 || j < 0 || i >= w || j >= h) ? kNaN : static_cast<double>(z[map.index(i, j)]);
  };
  // d/di at (i, j) over k cells each way: central where both are known, one-sided where one is.
  const auto derivative = [&](int i, int j, int di, int dj) {
    const double here = value(i, j);
    const double ahead = value(i + k * di, j + k * dj);
    const double behind = value(i - k * di, j - k * dj);
    if (std::isfinite(ahead) && std::isfinite(behind)) return (ahead - behind) / (2.0 * k * r);
    if (std::isfinite(ahead)) return (ahead - here) / (k * r);
    if (std::isfinite(behind)) return (here - behind) / (k * r);
    return 0.0;
  };
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (!std::isfinite(value(i, j))) continue;
      const double gx = derivative(i, j, 1, 0);
      const double gy = derivative(i, j, 0, 1);
      out[map.index(i, j)] = static_cast<float>(std::atan(std::hypot(gx, gy)));
    }
  }
  return out;
}

CostMap withSlopeCost(const CostMap& map, const RobotModel& robot, double free_slope, double lethal_slope) {
  if (!map.hasElevation()) return map;
  // The slope the wheels feel: over the contact points' half spacing, not cell to cell (which
  // would count the ground's small bumps as slopes).
  const double baseline = 0.25 * (robot.terrain.wheelbase + robot.terrain.track);
  const std::vector<float> slopes = slopeAngles(map, baseline);
  CostMap out = map;
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const std::uint8_t c = map.at(i, j);
      const double s = slopes[map.index(i, j)];
      if (c == cost::kUnknown || c == cost::kLethal || !std::isfinite(s))
        continue;  // unknown ground: no cost
      std::uint8_t slope_cost = 0;
      if (s > lethal_slope) {
        slope_cost = cost::kLethal;
      } else if (s > free_slope) {
        slope_cost = static_cast<std::uint8_t>(
            std::clamp(std::lround((s - free_slope) / (lethal_slope - free_slope) * cost::kMaxTraversable),
                       1L, static_cast<long>(cost::kMaxTraversable)));
      }
      out.set(i, j, std::max(c, slope_cost));
    }
  }
  return out;
}

ElevationGrid loadElevation(const std::filesystem::path& yaml_path) {
  const std::string where = yaml_path.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(where);
  } catch (const YAML::Exception& e) {
    throw Error(where + ": " + e.what());
  }
  if (!root || !root.IsMap()) throw Error(where + ": must be a YAML mapping");
  const auto need = [&](const char* key) {
    if (!root[key]) throw Error(where + ": missing '" + std::string(key) + "'");
    return root[key];
  };
  ElevationGrid g;
  double zmin = 0.0, zmax = 0.0;
  std::filesystem::path image;
  try {
    image = need("image").as<std::string>();
    g.info.resolution = need("resolution").as<double>();
    const auto origin = need("origin");
    if (!origin.IsSequence() || origin.size() < 2) throw Error(where + ": origin must be [x, y, yaw]");
    g.info.origin_x = origin[0].as<double>();
    g.info.origin_y = origin[1].as<double>();
    if (root["elevation_min"]) zmin = root["elevation_min"].as<double>();
    if (root["elevation_max"]) zmax = root["elevation_max"].as<double>();
  } catch (const YAML::Exception& e) {
    throw Error(where + ": " + e.what());
  }
  if (!(g.info.resolution > 0.0) || !std::isfinite(g.info.resolution)) {
    throw Error(where + ": resolution must be a positive number of metres per pixel");
  }
  if (!std::isfinite(zmin) || !std::isfinite(zmax) || zmax < zmin) {
    throw Error(where + ": elevation_min and elevation_max must be finite, min <= max");
  }
  if (image.is_relative()) image = yaml_path.parent_path() / image;
  const cv::Mat raw = cv::imread(image.string(), cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw Error(where + ": cannot read the image " + image.string());
  if (raw.channels() != 1) throw Error(where + ": the image must be grayscale, " + image.string());
  g.info.width = raw.cols;
  g.info.height = raw.rows;
  g.info.frame_id = "map";
  if (auto problem = g.info.validate(); !problem.empty()) throw Error(where + ": " + problem);
  g.z.resize(static_cast<std::size_t>(raw.cols) * static_cast<std::size_t>(raw.rows));
  for (int r = 0; r < raw.rows; ++r) {
    for (int c = 0; c < raw.cols; ++c) {
      double v = 0.0;
      switch (raw.depth()) {
        case CV_16U: v = zmin + raw.at<std::uint16_t>(r, c) / 65535.0 * (zmax - zmin); break;
        case CV_8U: v = zmin + raw.at<std::uint8_t>(r, c) / 255.0 * (zmax - zmin); break;
        case CV_32F: v = raw.at<float>(r, c); break;
        default: throw Error(where + ": the image must be 8-bit, 16-bit or 32-bit float");
      }
      // Row 0 is the top of the map.
      g.z[static_cast<std::size_t>(raw.rows - 1 - r) * static_cast<std::size_t>(raw.cols) +
          static_cast<std::size_t>(c)] = static_cast<float>(v);
    }
  }
  return g;
}

void saveElevation(const ElevationGrid& grid, const std::filesystem::path& yaml_path) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (const float v : grid.z) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) lo = hi = 0.0F;
  const double span = std::max(1e-6, static_cast<double>(hi - lo));
  cv::Mat img(grid.info.height, grid.info.width, CV_16U);
  for (int r = 0; r < grid.info.height; ++r) {
    for (int c = 0; c < grid.info.width; ++c) {
      const float v = grid.z[static_cast<std::size_t>(grid.info.height - 1 - r) *
                                 static_cast<std::size_t>(grid.info.width) +
                             static_cast<std::size_t>(c)];
      img.at<std::uint16_t>(r, c) =
          std::isfinite(v)
              ? static_cast<std::uint16_t>(std::lround(static_cast<double>(v - lo) / span * 65535.0))
              : 0;
    }
  }
  auto png = yaml_path;
  png.replace_extension(".png");
  if (!cv::imwrite(png.string(), img)) throw Error(png.string() + ": cannot write the image");
  std::ofstream out(yaml_path);
  out.precision(10);
  out << "image: " << png.filename().string() << "\nresolution: " << grid.info.resolution << "\norigin: ["
      << grid.info.origin_x << ", " << grid.info.origin_y << ", 0.0]\nelevation_min: " << lo
      << "\nelevation_max: " << static_cast<double>(lo) + span << "\n";
  if (!out) throw Error(yaml_path.string() + ": cannot write");
}

void setElevationFrom(CostMap& map, const ElevationGrid& grid) {
  std::vector<float> z(map.cells().size());
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const Vec2 c = map.cellCenter(i, j);
      z[map.index(i, j)] = static_cast<float>(bilinear(grid.info, grid.z, c.x(), c.y()));
    }
  }
  map.setElevation(std::move(z));
}

ElevationGrid generateTerrain(const GridInfo& grid, const TerrainOptions& options) {
  if (auto problem = grid.validate(); !problem.empty()) throw Error("terrain: " + problem);
  if (!(options.relief >= 0.0) || !(options.feature_size > 0.0)) {
    throw Error("terrain: relief must be >= 0 and feature_size > 0");
  }
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  struct Feature {
    double x, y, cos_a, sin_a, sigma_long, sigma_short, height;
  };
  const double area = grid.widthMetres() * grid.heightMetres();
  const double f = options.feature_size;
  const int count = std::max(1, static_cast<int>(std::lround(area / (f * f) * 0.6)));
  std::vector<Feature> features;
  for (int k = 0; k < count; ++k) {
    const double kind = unit(rng);
    Feature ft{};
    // Features may lie a little beyond the grid, so the edges are not flat.
    ft.x = grid.origin_x + (unit(rng) * 1.2 - 0.1) * grid.widthMetres();
    ft.y = grid.origin_y + (unit(rng) * 1.2 - 0.1) * grid.heightMetres();
    const double angle = unit(rng) * std::numbers::pi;
    ft.cos_a = std::cos(angle);
    ft.sin_a = std::sin(angle);
    if (kind < 0.5) {  // a hill
      ft.sigma_long = ft.sigma_short = f * (0.35 + 0.3 * unit(rng));
      ft.height = options.relief * (0.4 + 0.6 * unit(rng));
    } else if (kind < 0.8) {  // a ridge
      ft.sigma_long = f * (1.0 + 1.0 * unit(rng));
      ft.sigma_short = f * (0.3 + 0.2 * unit(rng));
      ft.height = options.relief * (0.3 + 0.5 * unit(rng));
    } else {  // a gully
      ft.sigma_long = f * (1.0 + 1.5 * unit(rng));
      ft.sigma_short = f * (0.15 + 0.1 * unit(rng));
      ft.height = -0.5 * options.relief * (0.4 + 0.6 * unit(rng));
    }
    features.push_back(ft);
  }
  ElevationGrid out{grid, std::vector<float>(grid.cellCount())};
  for (int j = 0; j < grid.height; ++j) {
    for (int i = 0; i < grid.width; ++i) {
      const double x = grid.origin_x + (i + 0.5) * grid.resolution;
      const double y = grid.origin_y + (j + 0.5) * grid.resolution;
      double z = options.base;
      for (const auto& ft : features) {
        const double dx = x - ft.x;
        const double dy = y - ft.y;
        const double along = (ft.cos_a * dx + ft.sin_a * dy) / ft.sigma_long;
        const double across = (-ft.sin_a * dx + ft.cos_a * dy) / ft.sigma_short;
        const double e = 0.5 * (along * along + across * across);
        if (e < 12.0) z += ft.height * std::exp(-e);
      }
      out.z[static_cast<std::size_t>(j) * static_cast<std::size_t>(grid.width) +
            static_cast<std::size_t>(i)] = static_cast<float>(z);
    }
  }
  return out;
}

}  // namespace tseasl
