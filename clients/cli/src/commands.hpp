#pragma once
// The subcommands of the `tseasl` CLI. Each registers itself on the CLI11 app and returns the
// process exit status when run: 0 success, 1 a negative result (no path, failed queries), 2 bad
// input (with a one-line error naming what is wrong).

#include <CLI/CLI.hpp>

#include <functional>

namespace tseasl::cli {

using Runner = std::function<int()>;

Runner addPlanCommand(CLI::App& app);
Runner addScenCheckCommand(CLI::App& app);
Runner addGenForestCommand(CLI::App& app);
Runner addPluginsCommand(CLI::App& app);
Runner addProfilesCommand(CLI::App& app);
Runner addHealthCommand(CLI::App& app);

/// "x,y,yaw" -> three numbers; throws CLI::ValidationError naming the option otherwise.
struct PoseArg {
  double x = 0.0, y = 0.0, yaw = 0.0;
};
PoseArg parsePoseArg(const std::string& text, const std::string& option);

}  // namespace tseasl::cli
