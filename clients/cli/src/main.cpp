// tseasl: plan offline on a map with a search-space plugin, check the 2D search against Moving AI
// scenarios, generate example forests, list plugins.

#include "commands.hpp"

#include "tseasl/core/error.hpp"

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"tseasl: regional planning for off-road ground robots (TSEASL)"};
  app.require_subcommand(1);
  const std::vector<std::pair<CLI::App*, tseasl::cli::Runner>> commands = [&] {
    std::vector<std::pair<CLI::App*, tseasl::cli::Runner>> list;
    auto add = [&](auto fn) {
      const auto before = app.get_subcommands({}).size();
      auto runner = fn(app);
      list.emplace_back(app.get_subcommands({})[before], std::move(runner));
    };
    add(tseasl::cli::addPlanCommand);
    add(tseasl::cli::addScenCheckCommand);
    add(tseasl::cli::addGenForestCommand);
    add(tseasl::cli::addPluginsCommand);
    add(tseasl::cli::addProfilesCommand);
    add(tseasl::cli::addHealthCommand);
    return list;
  }();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    for (const auto& [sub, run] : commands) {
      if (sub->parsed()) return run();
    }
  } catch (const tseasl::Error& e) {
    std::cerr << "tseasl: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tseasl: error: " << e.what() << "\n";
    return 2;
  }
  return 2;
}
