// tseasl scen-check MAP.map SCEN.scen [--limit N]: the 2D distance search against Moving AI.

#include "commands.hpp"

#include "tseasl/core/map_io.hpp"
#include "tseasl/core/movingai.hpp"

#include <iostream>
#include <memory>

namespace tseasl::cli {

Runner addScenCheckCommand(CLI::App& app) {
  struct Options {
    std::string map;
    std::string scen;
    std::size_t limit = 0;
    bool verbose = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("scen-check", "Check the 2D distance search against a Moving AI scenario");
  cmd->add_option("map", opt->map, "Moving AI .map file")->required();
  cmd->add_option("scen", opt->scen, "Moving AI .scen file")->required();
  cmd->add_option("--limit", opt->limit, "Check only the first N queries (0: all)");
  cmd->add_flag("--verbose", opt->verbose, "Print every query");
  return [opt] {
    const CostMap map = loadMovingAiMap(opt->map);
    const auto queries = loadMovingAiScenario(opt->scen);
    std::size_t passed = 0;
    std::size_t failed = 0;
    for (const auto& o : runMovingAiScenario(map, queries, opt->limit)) {
      const auto& q = o.query;
      if (o.passed) {
        ++passed;
      } else {
        ++failed;
      }
      if (!o.passed || opt->verbose) {
        std::cout << (o.passed ? "ok   " : "FAIL ") << "(" << q.start_x << "," << q.start_y << ") -> ("
                  << q.goal_x << "," << q.goal_y << "): expected "
                  << (q.expectsUnreachable() ? std::string("unreachable") : std::to_string(q.optimal_length))
                  << ", got "
                  << (std::isfinite(o.length) ? std::to_string(o.length) : std::string("unreachable"))
                  << "\n";
      }
    }
    std::cout << passed << " passed, " << failed << " failed\n";
    return failed == 0 ? 0 : 1;
  };
}

}  // namespace tseasl::cli
