// tseasl plugins: the plugins found in the plugin directories, with their parameters.

#include "commands.hpp"
#include "setup.hpp"

#include <iostream>
#include <memory>

namespace tseasl::cli {

Runner addPluginsCommand(CLI::App& app) {
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto* cmd = app.add_subcommand("plugins", "List the plugins and their parameters");
  cmd->add_option("--plugin-dir", *dirs, "Extra plugin directory (repeatable)");
  return [dirs] {
    host::PluginLoader loader(pluginDirs(*dirs, nullptr));
    std::vector<std::string> errors;
    for (const auto& info : loader.discover(&errors)) {
      std::cout << info.type_name << " ("
                << (info.kind == plugin::PluginKind::kArbiter ? "arbiter" : "search space") << ", ABI "
                << info.abi_version << "): " << info.description << "\n  " << info.path.string() << "\n";
      std::vector<plugin::ParameterDescription> params;
      if (info.kind == plugin::PluginKind::kSearchSpace) {
        params = loader.createSearchSpaceFromFile(info.path)->describeParameters();
      } else {
        params = loader.createArbiterFromFile(info.path)->describeParameters();
      }
      for (const auto& p : params) {
        std::cout << "    " << p.name << " (" << plugin::toString(p.type) << ", default "
                  << plugin::toString(p.default_value) << "): " << p.description << "\n";
      }
    }
    for (const auto& e : errors) std::cerr << "tseasl: warning: " << e << "\n";
    return 0;
  };
}

}  // namespace tseasl::cli
