#include "tseasl/core/map_io.hpp"

#include "tseasl/core/error.hpp"

#include <yaml-cpp/yaml.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace tseasl {
namespace fs = std::filesystem;

std::uint8_t occupancyToCost(int occupancy) {
  if (occupancy == 100) return cost::kLethal;
  if (occupancy == 99) return cost::kInscribed;
  if (occupancy == 0) return cost::kFree;
  if (occupancy < 0 || occupancy > 100) return cost::kUnknown;
  // 1..98 spread over 1..252.
  return static_cast<std::uint8_t>(1 + std::lround((occupancy - 1) * 251.0 / 97.0));
}

int costToOccupancy(std::uint8_t c) {
  if (c == cost::kUnknown) return -1;
  if (c == cost::kLethal) return 100;
  if (c == cost::kInscribed) return 99;
  if (c == cost::kFree) return 0;
  return 1 + static_cast<int>(std::lround((c - 1) * 97.0 / 251.0));
}

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw Error(file.string() + ": " + what);
}

template <class T>
T required(const YAML::Node& root, const char* key, const fs::path& file) {
  const YAML::Node node = root[key];
  if (!node) fail(file, std::string("missing key '") + key + "'");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(file, std::string("key '") + key + "' has the wrong type");
  }
}

}  // namespace

RosMapMetadata readRosMapYaml(const fs::path& yaml_path) {
  if (!fs::exists(yaml_path)) fail(yaml_path, "no such file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path.string());
  } catch (const YAML::Exception& e) {
    fail(yaml_path, std::string("malformed YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(yaml_path, "expected a YAML mapping with image, resolution, origin");
  RosMapMetadata m;
  const auto image = required<std::string>(root, "image", yaml_path);
  m.image = fs::path(image).is_absolute() ? fs::path(image) : yaml_path.parent_path() / image;
  m.resolution = required<double>(root, "resolution", yaml_path);
  if (!std::isfinite(m.resolution) || m.resolution <= 0.0) {
    fail(yaml_path, "resolution must be positive, got " + std::to_string(m.resolution));
  }
  const auto origin = required<std::vector<double>>(root, "origin", yaml_path);
  if (origin.size() != 3) fail(yaml_path, "origin must be [x, y, yaw]");
  m.origin_x = origin[0];
  m.origin_y = origin[1];
  m.origin_yaw = origin[2];
  if (root["negate"]) {
    try {
      m.negate = root["negate"].as<int>() != 0;
    } catch (const YAML::Exception&) {
      m.negate = required<bool>(root, "negate", yaml_path);
    }
  }
  if (root["occupied_thresh"]) m.occupied_thresh = required<double>(root, "occupied_thresh", yaml_path);
  if (root["free_thresh"]) m.free_thresh = required<double>(root, "free_thresh", yaml_path);
  if (!(m.free_thresh >= 0.0 && m.free_thresh <= m.occupied_thresh && m.occupied_thresh <= 1.0)) {
    fail(yaml_path, "thresholds must satisfy 0 <= free_thresh <= occupied_thresh <= 1");
  }
  if (root["mode"]) {
    const auto mode = required<std::string>(root, "mode", yaml_path);
    if (mode == "trinary") {
      m.mode = MapMode::kTrinary;
    } else if (mode == "scale") {
      m.mode = MapMode::kScale;
    } else if (mode == "raw") {
      m.mode = MapMode::kRaw;
    } else {
      fail(yaml_path, "mode must be trinary, scale or raw, got '" + mode + "'");
    }
  }
  return m;
}

CostMap loadRosMap(const fs::path& yaml_path) {
  const RosMapMetadata meta = readRosMapYaml(yaml_path);
  if (!fs::exists(meta.image)) fail(yaml_path, "image " + meta.image.string() + " not found");
  cv::Mat raw = cv::imread(meta.image.string(), cv::IMREAD_UNCHANGED);
  if (raw.empty()) fail(meta.image, "cannot be read as an image");
  if (raw.depth() == CV_16U) raw.convertTo(raw, CV_8U, 1.0 / 257.0);
  if (raw.depth() != CV_8U) fail(meta.image, "unsupported pixel depth (expected 8 or 16 bit)");

  cv::Mat gray;
  cv::Mat alpha;
  switch (raw.channels()) {
    case 1: gray = raw; break;
    case 2: {
      std::vector<cv::Mat> ch;
      cv::split(raw, ch);
      gray = ch[0];
      alpha = ch[1];
      break;
    }
    case 3:
    case 4: {
      // map_server averages the colour channels; a fourth channel is alpha.
      std::vector<cv::Mat> ch;
      cv::split(raw, ch);
      cv::Mat sum;
      cv::add(ch[0], 0, sum, cv::noArray(), CV_32S);
      cv::add(sum, ch[1], sum, cv::noArray(), CV_32S);
      cv::add(sum, ch[2], sum, cv::noArray(), CV_32S);
      sum.convertTo(gray, CV_8U, 1.0 / 3.0);
      if (raw.channels() == 4) alpha = ch[3];
      break;
    }
    default: fail(meta.image, "unsupported channel count");
  }

  GridInfo info;
  info.resolution = meta.resolution;
  info.width = gray.cols;
  info.height = gray.rows;
  info.origin_x = meta.origin_x;
  info.origin_y = meta.origin_y;
  CostMap map(info, cost::kUnknown);
  for (int r = 0; r < gray.rows; ++r) {
    const auto* row = gray.ptr<std::uint8_t>(r);
    const auto* arow = alpha.empty() ? nullptr : alpha.ptr<std::uint8_t>(r);
    const int j = gray.rows - 1 - r;  // the image's top row is the map's highest y
    for (int c = 0; c < gray.cols; ++c) {
      const int v = row[c];
      int occupancy = -1;
      if (meta.mode == MapMode::kRaw) {
        occupancy = v <= 100 ? v : -1;
      } else {
        const double p = meta.negate ? v / 255.0 : (255.0 - v) / 255.0;
        if (p > meta.occupied_thresh) {
          occupancy = 100;
        } else if (p < meta.free_thresh) {
          occupancy = 0;
        } else if (meta.mode == MapMode::kScale && !(arow != nullptr && arow[c] < 255)) {
          const double ratio = (p - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh);
          occupancy = std::clamp(static_cast<int>(std::lround(1.0 + 97.0 * ratio)), 1, 98);
        }
      }
      map.set(c, j, occupancyToCost(occupancy));
    }
  }
  return map;
}

fs::path saveRosMap(const CostMap& map, const fs::path& yaml_path) {
  // Raw mode stores OccupancyGrid values directly (255 = unknown), the one map_server mode that
  // represents free, cost, inscribed, lethal and unknown cells without an alpha channel.
  fs::path image = yaml_path;
  image.replace_extension(".pgm");
  cv::Mat img(map.height(), map.width(), CV_8U);
  for (int j = 0; j < map.height(); ++j) {
    auto* row = img.ptr<std::uint8_t>(map.height() - 1 - j);
    for (int i = 0; i < map.width(); ++i) {
      const int occ = costToOccupancy(map.at(i, j));
      row[i] = occ < 0 ? std::uint8_t{255} : static_cast<std::uint8_t>(occ);
    }
  }
  if (!cv::imwrite(image.string(), img)) fail(image, "cannot be written");
  std::ofstream out(yaml_path);
  if (!out) fail(yaml_path, "cannot be written");
  out << "image: " << image.filename().string() << "\n"
      << "mode: raw\n"
      << "resolution: " << map.resolution() << "\n"
      << "origin: [" << map.info().origin_x << ", " << map.info().origin_y << ", 0.0]\n"
      << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  return image;
}

CostMap loadMovingAiMap(const fs::path& path) {
  std::ifstream in(path);
  if (!in) fail(path, "cannot be opened");
  std::string word;
  int height = -1;
  int width = -1;
  while (in >> word) {
    if (word == "type") {
      in >> word;
    } else if (word == "height") {
      in >> height;
    } else if (word == "width") {
      in >> width;
    } else if (word == "map") {
      break;
    } else {
      fail(path, "unexpected header word '" + word + "'");
    }
  }
  if (word != "map" || height <= 0 || width <= 0) {
    fail(path, "expected header lines 'type', 'height H', 'width W', 'map'");
  }
  GridInfo info;
  info.resolution = 1.0;
  info.width = width;
  info.height = height;
  CostMap map(info, cost::kFree);
  std::string line;
  std::getline(in, line);  // rest of the "map" line
  for (int y = 0; y < height; ++y) {
    if (!std::getline(in, line))
      fail(path, "has " + std::to_string(y) + " rows, header says " + std::to_string(height));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (static_cast<int>(line.size()) < width) {
      fail(path, "row " + std::to_string(y) + " has " + std::to_string(line.size()) + " cells, expected " +
                     std::to_string(width));
    }
    for (int x = 0; x < width; ++x) {
      const char ch = line[static_cast<std::size_t>(x)];
      std::uint8_t v = cost::kFree;
      switch (ch) {
        case '.':
        case 'G':
        case 'S': v = cost::kFree; break;
        case '@':
        case 'O':
        case 'T':
        case 'W': v = cost::kLethal; break;
        default: fail(path, std::string("unknown cell character '") + ch + "' in row " + std::to_string(y));
      }
      const CellIndex c = movingAiToCell(map, x, y);
      map.set(c.i, c.j, v);
    }
  }
  return map;
}

std::vector<MovingAiQuery> loadMovingAiScenario(const fs::path& path) {
  std::ifstream in(path);
  if (!in) fail(path, "cannot be opened");
  std::string line;
  std::vector<MovingAiQuery> queries;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.rfind("version", 0) == 0) continue;
    std::istringstream fields(line);
    MovingAiQuery q;
    if (!(fields >> q.bucket >> q.map_name >> q.map_width >> q.map_height >> q.start_x >> q.start_y >>
          q.goal_x >> q.goal_y >> q.optimal_length)) {
      fail(path, "line " + std::to_string(line_no) + " is not a scenario line");
    }
    queries.push_back(q);
  }
  return queries;
}

CostMap loadMap(const fs::path& path) {
  const auto ext = path.extension().string();
  if (ext == ".yaml" || ext == ".yml") return loadRosMap(path);
  if (ext == ".map") return loadMovingAiMap(path);
  fail(path, "unknown map format (expected a map_server .yaml or a Moving AI .map)");
}

}  // namespace tseasl
