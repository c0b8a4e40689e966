#pragma once
// A real tseasl-server process on a free loopback port, for the integration tests: started with
// a configuration file, found through its --port-file, stopped with SIGTERM (or killed) at the end.
// Used by the integration tests and the server benchmarks.

#include "child_process.hpp"
#include "test_support.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace tseasl::test {

/// A unique scratch directory under the system's temp directory.
inline std::filesystem::path scratchDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("tseasl-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

class ServerProcess {
 public:
  /// Starts the server; `extra` are more command-line arguments. Fails the test if it does not
  /// come up within `timeout`.
  /// `server`: the binary to run (another build's, for a benchmark's baseline; its own plugins).
  explicit ServerProcess(const std::filesystem::path& config, std::vector<std::string> extra = {},
                         std::chrono::seconds timeout = std::chrono::seconds(60),
                         const std::filesystem::path& server = binary("tseasl-server")) {
    dir_ = scratchDir("server-" + std::to_string(counter()++));
    const auto port_file = dir_ / "port";
    log_ = dir_ / "server.log";
    std::vector<std::string> args = {
        server.string(), "--config",     config.string(),         "--listen",
        "127.0.0.1:0",   "--port-file",  port_file.string(),      "--metrics-listen",
        "off",           "--plugin-dir", testPluginDir().string()};
    args.insert(args.end(), extra.begin(), extra.end());
    child_ = std::make_unique<ChildProcess>(args, std::map<std::string, std::string>{}, log_);
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      if (std::filesystem::exists(port_file)) {
        std::ifstream(port_file) >> port_;
        if (port_ > 0) return;
      }
      if (!child_->alive()) {
        start_error_ = "tseasl-server exited at start:\n" + log();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    start_error_ = "tseasl-server did not start within the timeout:\n" + log();
  }
  ~ServerProcess() {
    child_->stop(SIGKILL, std::chrono::seconds(5));
    std::filesystem::remove_all(dir_);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  [[nodiscard]] bool running() const { return child_->pid() > 0 && port_ > 0; }
  [[nodiscard]] const std::string& startError() const { return start_error_; }
  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] pid_t pid() const { return child_->pid(); }
  [[nodiscard]] std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  [[nodiscard]] std::string log() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  /// Kills it at once (SIGKILL), as a crash or a lost host would.
  void kill() { child_->stop(SIGKILL, std::chrono::seconds(5)); }

  /// Sends SIGTERM and waits; the exit code, or nullopt if it did not exit within `timeout`.
  std::optional<int> terminate(std::chrono::seconds timeout = std::chrono::seconds(30)) {
    return child_->terminate(SIGTERM, timeout);
  }

  /// Resident memory of the server process, bytes (VmRSS).
  [[nodiscard]] std::size_t residentBytes() const {
    std::ifstream in("/proc/" + std::to_string(child_->pid()) + "/status");
    std::string key;
    while (in >> key) {
      if (key == "VmRSS:") {
        std::size_t kb = 0;
        in >> kb;
        return kb * 1024;
      }
      in.ignore(1 << 20, '\n');
    }
    return 0;
  }

 private:
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::filesystem::path dir_;
  std::filesystem::path log_;
  std::unique_ptr<ChildProcess> child_;
  int port_ = 0;
  std::string start_error_;
};

}  // namespace tseasl::test
