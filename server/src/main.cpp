// tseasl-server: the remote regional-planning service.
//
//   tseasl-server --config deploy/config/default.yaml
//   tseasl-server --check-config my.yaml      (validate, name every error, do not serve)

#include "auth.hpp"
#include "server.hpp"
#include "server_options.hpp"

#include "tseasl/core/error.hpp"
#include "tseasl/host/registry.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <csignal>
#include <fstream>
#include <iostream>
#include <thread>

namespace {

struct Options {
  std::string config;
  std::string check_config;
  std::string listen;
  std::string metrics_listen;
  std::string port_file;
  std::string log_level;
  std::string replica_id;
  std::vector<std::string> plugin_dirs;
  int planning_threads = 0;
  bool allow_insecure = false;
  tseasl::server::TlsOptions tls;  ///< --tls-*: override server.tls (a container's mounted files)
};

/// Loads the configuration, the server section and every plugin; prints every error.
std::shared_ptr<tseasl::host::Registry> load(const std::string& file, const Options& o,
                                             tseasl::server::ServerOptions& server, bool& ok) {
  std::vector<std::string> errors;
  const tseasl::host::Config config = tseasl::host::loadConfigFile(file, errors);
  server = tseasl::server::parseServerOptions(config.server, errors);
  // Files named in the server section are relative to the configuration's folder.
  const auto base = std::filesystem::absolute(file).parent_path();
  for (std::string* path :
       {&server.tls.cert_file, &server.tls.key_file, &server.tls.client_ca_file, &server.tokens_file}) {
    if (!path->empty() && std::filesystem::path(*path).is_relative()) *path = (base / *path).string();
  }
  if (!server.tokens_file.empty()) {
    try {
      (void)tseasl::server::IdentityTable::load(server.tokens_file);
    } catch (const std::exception& e) {
      errors.push_back(std::string("server.auth.tokens_file: ") + e.what());
    }
  }
  std::vector<std::filesystem::path> extra(o.plugin_dirs.begin(), o.plugin_dirs.end());
  for (const auto& d : tseasl::host::defaultPluginDirs()) extra.push_back(d);
  auto registry = tseasl::host::Registry::build(config, extra, errors);
  if (config.profiles.empty()) errors.push_back("profiles: the configuration declares no profile");
  for (const auto& e : errors) std::cerr << file << ": " << e << "\n";
  ok = errors.empty();
  return registry;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tseasl-server: remote regional planning for off-road ground robots over gRPC"};
  Options o;
  app.add_option("--config", o.config,
                 "YAML configuration (server, robots, search_spaces, arbiters, profiles)");
  app.add_option("--check-config", o.check_config, "Validate a configuration, name every error, and exit");
  app.add_option("--listen", o.listen, "Override server.listen (host:port; port 0 picks a free one)");
  app.add_option("--metrics-listen", o.metrics_listen, "Override server.metrics_listen (host:port, 'off')");
  app.add_option("--planning-threads", o.planning_threads, "Override server.planning_threads")
      ->check(CLI::Range(1, 256));
  app.add_option("--port-file", o.port_file, "Write the bound port to this file once serving");
  app.add_option("--log-level", o.log_level,
                 "Override server.log_level (trace, debug, info, warn, error, off)");
  app.add_option("--tls-cert", o.tls.cert_file, "Override server.tls.cert_file (PEM certificate chain)");
  app.add_option("--tls-key", o.tls.key_file, "Override server.tls.key_file (PEM private key)");
  app.add_option("--tls-client-ca", o.tls.client_ca_file,
                 "Override server.tls.client_ca_file (PEM CA bundle)");
  app.add_option("--client-auth", o.tls.client_auth, "Override server.tls.client_auth")
      ->check(CLI::IsMember({"none", "request", "require"}));
  app.add_flag("--allow-insecure", o.allow_insecure,
               "Set server.allow_insecure: serve plaintext on a non-loopback --listen (a trusted network)");
  app.add_option("--replica-id", o.replica_id, "Override server.replica_id (HelloAck.server_id)");
  app.add_option("--plugin-dir", o.plugin_dirs, "Extra plugin directory (repeatable)");
  // A later occurrence of an override wins (scripts append to a base command line).
  for (auto* opt : app.get_options()) {
    if (opt->get_expected_max() == 1) opt->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  }
  CLI11_PARSE(app, argc, argv);

  auto logger = spdlog::stderr_color_mt("tseasl");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");

  if (!o.check_config.empty()) {
    tseasl::server::ServerOptions server;
    bool ok = false;
    auto registry = load(o.check_config, o, server, ok);
    if (!ok) return 2;
    std::cout << o.check_config << ": OK (" << registry->profiles().size() << " profiles, "
              << registry->searchSpaces().size() << " search spaces, " << registry->arbiters().size()
              << " arbiters)\n";
    return 0;
  }
  if (o.config.empty()) {
    std::cerr << "tseasl-server: --config FILE is required (or --check-config FILE)\n";
    return 2;
  }

  // Signals are taken by a dedicated thread with sigwait, so block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  tseasl::server::ServerOptions server_options;
  bool ok = false;
  auto registry = load(o.config, o, server_options, ok);
  if (!ok) return 2;
  if (!o.listen.empty()) server_options.listen = o.listen;
  if (!o.metrics_listen.empty())
    server_options.metrics_listen = o.metrics_listen == "off" ? "" : o.metrics_listen;
  if (o.planning_threads > 0) server_options.planning_threads = o.planning_threads;
  if (!o.log_level.empty()) server_options.log_level = o.log_level;
  if (!o.replica_id.empty()) server_options.replica_id = o.replica_id;
  if (o.allow_insecure) server_options.allow_insecure = true;
  if (!o.tls.cert_file.empty() || !o.tls.key_file.empty() || !o.tls.client_ca_file.empty() ||
      o.tls.client_auth != "none") {
    auto& tls = server_options.tls;
    for (auto [flag, value] : {std::pair{&o.tls.cert_file, &tls.cert_file},
                               {&o.tls.key_file, &tls.key_file},
                               {&o.tls.client_ca_file, &tls.client_ca_file}}) {
      if (!flag->empty()) *value = *flag;
    }
    if (o.tls.client_auth != "none") tls.client_auth = o.tls.client_auth;
    std::vector<std::string> errors;
    tseasl::server::checkTlsOptions(tls, errors);
    for (const auto& e : errors) std::cerr << "tseasl-server: " << e << " (with the --tls options)\n";
    if (!errors.empty()) return 2;
  }
  spdlog::set_level(spdlog::level::from_str(server_options.log_level));

  std::unique_ptr<tseasl::server::Server> server;
  try {
    server = std::make_unique<tseasl::server::Server>(registry, server_options);
  } catch (const std::exception& e) {
    std::cerr << "tseasl-server: " << e.what() << "\n";
    return 2;
  }
  if (!o.port_file.empty()) {
    const std::string tmp = o.port_file + ".tmp";
    std::ofstream(tmp) << server->port() << "\n";
    std::filesystem::rename(tmp, o.port_file);
  }
  std::thread waiter([&server, &signals] {
    for (;;) {
      int sig = 0;
      sigwait(&signals, &sig);
      if (sig == SIGHUP) {
        spdlog::info("received SIGHUP: reloading");
        server->reload();
        continue;
      }
      spdlog::info("received {}", sig == SIGINT ? "SIGINT" : "SIGTERM");
      server->drain();
      return;
    }
  });
  server->wait();
  waiter.join();
  server.reset();
  spdlog::info("stopped");
  return 0;
}
