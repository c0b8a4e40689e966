// tseasl gen-forest --out F.yaml: a seeded forest map (ROS map_server format).

#include "commands.hpp"

#include "tseasl/core/forest.hpp"
#include "tseasl/core/map_io.hpp"

#include <filesystem>
#include <iostream>
#include <memory>

namespace tseasl::cli {

Runner addGenForestCommand(CLI::App& app) {
  struct Options {
    ForestOptions forest;
    std::string out;
    std::vector<std::string> clear;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("gen-forest", "Generate a seeded forest map (map_server YAML + PGM)");
  cmd->add_option("--out", opt->out, "Output .yaml (the .pgm is written beside it)")->required();
  cmd->add_option("--seed", opt->forest.seed, "Random seed")->capture_default_str();
  cmd->add_option("--width", opt->forest.width_m, "Width (m)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--height", opt->forest.height_m, "Height (m)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--resolution", opt->forest.resolution, "Metres per cell")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tree-cover", opt->forest.tree_cover, "Fraction of the area covered by trees")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.6));
  cmd->add_option("--brush-max-cost", opt->forest.brush_max_cost, "Highest brush cost (0: no brush)")
      ->capture_default_str()
      ->check(CLI::Range(0, 252));
  cmd->add_option("--keep-clear", opt->clear, "x,y,radius: a disc without trees (repeatable)");
  return [opt] {
    for (const auto& c : opt->clear) {
      const PoseArg p = parsePoseArg(c, "--keep-clear");
      opt->forest.keep_clear.push_back({p.x, p.y, p.yaw});
    }
    const CostMap map = generateForest(opt->forest);
    const std::filesystem::path yaml = opt->out;
    if (yaml.has_parent_path()) std::filesystem::create_directories(yaml.parent_path());
    const auto image = saveRosMap(map, yaml);
    std::cout << "wrote " << yaml.string() << " and " << image.string() << " (" << map.width() << " x "
              << map.height() << " cells at " << map.resolution() << " m)\n";
    return 0;
  };
}

}  // namespace tseasl::cli
