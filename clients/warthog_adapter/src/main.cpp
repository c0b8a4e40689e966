// tseasl-warthog-adapter: the ROS 1 bridge between a Clearpath Warthog and the planning service.
//
//   tseasl-warthog-adapter --config warthog_adapter.yaml [ROS remappings...]

#include "tseasl/warthog/adapter.hpp"

#include "tseasl/client/channel_flags.hpp"
#include "tseasl/core/error.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  // ROS takes its own arguments (remappings, __name:=...) out of argv first.
  tseasl::warthog::initRos(argc, argv, "tseasl_warthog_adapter");
  CLI::App app{
      "tseasl-warthog-adapter: streams a Warthog's cost map, odometry and goals to a tseasl-server and "
      "publishes the selected trajectories (nav_msgs/Path, MultiDOFJointTrajectory, optionally cmd_vel)"};
  std::string config_file;
  std::string server;
  app.add_option("--config", config_file, "Adapter configuration (YAML; see the README for every key)");
  app.add_option("--server", server, "Override the configuration's server address");
  tseasl::client::ChannelOptions channel;  // flags override the configuration's keys
  tseasl::client::addChannelFlags(app, channel);
  app.allow_extras();
  CLI11_PARSE(app, argc, argv);
  tseasl::warthog::AdapterConfig config;
  try {
    if (!config_file.empty()) config = tseasl::warthog::loadAdapterConfig(config_file);
  } catch (const tseasl::Error& e) {
    std::cerr << "tseasl-warthog-adapter: " << e.what() << "\n";
    return 2;
  }
  if (!server.empty()) config.server = server;
  auto& c = config.channel;
  c.tls = c.tls || channel.tls;
  for (auto [flag, key] :
       {std::pair{&channel.ca_file, &c.ca_file}, std::pair{&channel.cert_file, &c.cert_file},
        std::pair{&channel.key_file, &c.key_file}, std::pair{&channel.server_name, &c.server_name},
        std::pair{&channel.token_file, &c.token_file}}) {
    if (!flag->empty()) *key = *flag;
  }
  std::unique_ptr<tseasl::warthog::Adapter> adapter;
  try {
    adapter = std::make_unique<tseasl::warthog::Adapter>(config);
  } catch (const tseasl::client::ClientError& e) {
    std::cerr << "tseasl-warthog-adapter: " << e.what() << "\n";
    return 2;
  }
  tseasl::warthog::RosIo::info("tseasl-warthog-adapter: server " + config.server + ", robot '" +
                               config.robot_id + "', profile '" + config.profile + "', " +
                               (config.track ? "tracking on cmd_vel" : "publishing paths"));
  adapter->run();
  return 0;
}
