// tseasl plugins: the plugins found in the plugin directories, with their parameters.
// tseasl profiles --server: what a running server offers.

#include "commands.hpp"
#include "setup.hpp"

#include "tseasl/client/channel_flags.hpp"
#include "tseasl/client/client.hpp"
#include "tseasl/core/error.hpp"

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

Runner addProfilesCommand(CLI::App& app) {
  auto server = std::make_shared<std::string>();
  auto channel = std::make_shared<client::ChannelOptions>();
  auto* cmd =
      app.add_subcommand("profiles", "List a server's profiles and loaded plugins with their parameters");
  cmd->add_option("--server", *server, "tseasl-server address, host:port")->required();
  client::addChannelFlags(*cmd, *channel);
  return [server, channel] {
    client::Client client(*server, *channel);
    v1::ListProfilesResponse list;
    if (auto st = client.listProfiles(list); !st.ok()) throw Error(*server + ": " + st.toString());
    std::cout << "server " << *server << " (tseasl " << list.server_version() << ", plugin ABI "
              << list.abi_version() << ")\nprofiles:\n";
    for (const auto& p : list.profiles()) {
      std::cout << "  " << p.name() << ": search space " << p.search_space() << ", arbiter " << p.arbiter()
                << ", robot " << p.robot() << "\n";
    }
    std::cout << "plugins:\n";
    for (const auto& p : list.plugins()) {
      std::cout << "  " << p.id() << " (" << p.kind() << ", plugin " << p.plugin() << ")\n    " << p.file()
                << "\n";
      for (const auto& q : p.parameters()) {
        std::cout << "    " << q.name() << " = " << q.value() << " (" << q.type() << ", default "
                  << q.default_value() << (q.range().empty() ? "" : ", " + q.range())
                  << "): " << q.description() << "\n";
      }
    }
    return 0;
  };
}

Runner addHealthCommand(CLI::App& app) {
  auto server = std::make_shared<std::string>();
  auto channel = std::make_shared<client::ChannelOptions>();
  auto timeout_s = std::make_shared<double>(3.0);
  auto* cmd = app.add_subcommand(
      "health",
      "Ask a server's grpc.health.v1 whether it serves: exit 0 SERVING, 1 not serving (draining), 2 "
      "unreachable (for container and load-balancer health checks)");
  cmd->add_option("--server", *server, "tseasl-server address, host:port")->required();
  cmd->add_option("--timeout", *timeout_s, "Seconds to wait for the answer")->check(CLI::Range(0.1, 60.0));
  client::addChannelFlags(*cmd, *channel);
  return [server, channel, timeout_s] {
    client::Client client(*server, *channel);
    bool serving = false;
    const auto st = client.health(serving, std::chrono::milliseconds(static_cast<int>(*timeout_s * 1000)));
    if (!st.ok()) throw Error(*server + ": " + st.toString());
    std::cout << *server << ": " << (serving ? "SERVING" : "NOT_SERVING") << "\n";
    return serving ? 0 : 1;
  };
}

}  // namespace tseasl::cli
