#pragma once
// A real nginx in front of tseasl-server replicas, for the fleet tests and benchmarks: the shipped
// site configuration (deploy/nginx/tseasl.conf) with its upstream servers and its listener moved
// to the given loopback ports, in the foreground, as one process (so that it dies with the test),
// with every file it writes in a scratch directory.

#include "child_process.hpp"
#include "net.hpp"

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace tseasl::test {

class NginxProcess {
 public:
  /// `replica_ports`: up to the three upstream servers of the shipped file, in order.
  NginxProcess(const std::filesystem::path& dir, const std::vector<int>& replica_ports) : dir_(dir) {
    std::filesystem::create_directories(dir_);
    std::ifstream in(std::filesystem::path(TSEASL_SOURCE_DIR) / "deploy/nginx/tseasl.conf");
    std::string site{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    // The shipped upstream lists 127.0.0.1:50051..50053; these replicas instead, with the
    // shipped parameters (max_fails).
    std::smatch shipped;
    if (std::regex_search(site, shipped, std::regex("server 127\\.0\\.0\\.1:5005[1-9]([^;]*);"))) {
      server_parameters_ = shipped[1].str();
    }
    std::string servers;
    for (const int port : replica_ports) {
      servers += "server 127.0.0.1:" + std::to_string(port) + server_parameters_ + ";\n    ";
    }
    site = std::regex_replace(site, std::regex("(server 127\\.0\\.0\\.1:5005[0-9] [^;]*;\\s*)+"), servers);
    port_ = freePort();
    site = std::regex_replace(site, std::regex("listen 127\\.0\\.0\\.1:50050 "),
                              "listen 127.0.0.1:" + std::to_string(port_) + " ");
    std::ofstream(dir_ / "tseasl.conf") << site;
    const std::string d = dir_.string();
    std::ofstream(dir_ / "nginx.conf")
        << "daemon off;\nmaster_process off;\nworker_processes 1;\npid " << d << "/nginx.pid;\nerror_log "
        << d << "/error.log notice;\n"
        << "events { worker_connections 4096; }\nhttp {\n  access_log off;\n"
        << "  client_body_temp_path " << d << "/body;\n  proxy_temp_path " << d
        << "/proxy;\n  fastcgi_temp_path " << d << "/fastcgi;\n  uwsgi_temp_path " << d
        << "/uwsgi;\n  scgi_temp_path " << d << "/scgi;\n  include " << d << "/tseasl.conf;\n}\n";
    child_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{"nginx", "-p", d, "-c", (dir_ / "nginx.conf").string()},
        std::map<std::string, std::string>{}, dir_ / "nginx.out");
    for (int k = 0; k < 200 && !acceptsConnections(port_); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    running_ =
        acceptsConnections(port_) && site.find(std::to_string(replica_ports.front())) != std::string::npos;
  }

  /// Stops nginx, then removes its folder (configuration, logs, temporary files).
  ~NginxProcess() {
    child_.reset();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  NginxProcess(const NginxProcess&) = delete;
  NginxProcess& operator=(const NginxProcess&) = delete;
  NginxProcess(NginxProcess&&) = delete;
  NginxProcess& operator=(NginxProcess&&) = delete;

  /// Whether nginx is installed at all (the fleet tests skip without it; CI installs it).
  static bool available() { return std::system("command -v nginx >/dev/null 2>&1") == 0; }

  [[nodiscard]] bool running() const { return running_; }
  [[nodiscard]] std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  [[nodiscard]] std::string log() const {
    std::ifstream a(dir_ / "nginx.out"), b(dir_ / "error.log");
    return std::string{std::istreambuf_iterator<char>(a), std::istreambuf_iterator<char>()} +
           std::string{std::istreambuf_iterator<char>(b), std::istreambuf_iterator<char>()};
  }

 private:
  std::filesystem::path dir_;
  int port_ = 0;
  std::string server_parameters_;
  bool running_ = false;
  std::unique_ptr<ChildProcess> child_;
};

}  // namespace tseasl::test
