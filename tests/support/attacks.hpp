#pragma once
// Misbehaving clients against a real server, shared by the abuse tests (which assert that each is
// refused or contained while a good robot plans) and tseasl_abuse_bench (which measures the good
// robot's latency and the server's memory during each). Each attack runs until `stop` is set and
// counts the status codes it got back.
//
// SecureFiles makes what a server with TLS and identities needs: scripts/make-pki.sh's CA and
// server certificate, and an identities file with a token per name in `robots` (role robot) and
// "tool" (role tool).

#include "server_process.hpp"

#include "tseasl/api/convert.hpp"
#include "tseasl/client/client.hpp"
#include "tseasl/core/forest.hpp"

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace tseasl::test {

/// SHA-256 of `text` in hex, by sha256sum (as an operator makes a tokens file's entries).
inline std::string sha256Hex(const std::string& text) {
  const auto file = std::filesystem::temp_directory_path() / ("tseasl-sha-" + std::to_string(::getpid()));
  std::ofstream(file) << text;
  FILE* pipe = ::popen(("sha256sum " + file.string()).c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("sha256sum");
  char buf[65] = {};
  const std::size_t n = std::fread(buf, 1, 64, pipe);
  ::pclose(pipe);
  std::filesystem::remove(file);
  if (n != 64) throw std::runtime_error("sha256sum printed no digest");
  return {buf, 64};
}

/// The bearer token of `options` on a raw call, as the SDK's Client sends it.
inline void addToken(grpc::ClientContext& ctx, const client::ChannelOptions& options) {
  if (options.token_file.empty()) return;
  std::string token;
  std::ifstream(options.token_file) >> token;
  ctx.AddMetadata("authorization", "Bearer " + token);
}

struct SecureFiles {
  std::filesystem::path dir;
  std::filesystem::path config;  ///< the default configuration with TLS and authentication on

  /// `robots`: identities of role robot (robot id = identity); each gets dir/<name>.token.
  SecureFiles(const std::string& name, const std::vector<std::string>& robots,
              const std::string& extra_server = "")
      : dir(scratchDir(name)) {
    const std::string make =
        std::string(TSEASL_SOURCE_DIR) + "/scripts/make-pki.sh " + (dir / "pki").string() + " >/dev/null";
    if (std::system(make.c_str()) != 0) throw std::runtime_error("scripts/make-pki.sh failed");
    std::ofstream ids(dir / "ids.yaml");
    ids << "identities:\n";
    std::vector<std::string> all = robots;
    all.push_back("tool");
    for (const auto& r : all) {
      const std::string token = r + "-secret-" + std::to_string(::getpid());
      std::ofstream(dir / (r + ".token")) << token;
      ids << "  " << r << ": {role: " << (r == "tool" ? "tool" : "robot")
          << ", token_sha256: " << sha256Hex(token) << "}\n";
    }
    ids.close();
    std::ifstream in(std::filesystem::path(TSEASL_SOURCE_DIR) / "deploy/config/default.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string p = (dir / "pki").string();
    text.insert(text.find("server:\n") + 8, "  tls: {cert_file: " + p + "/server.pem, key_file: " + p +
                                                "/server.key}\n  auth: {tokens_file: " +
                                                (dir / "ids.yaml").string() + "}\n" + extra_server);
    config = dir / "config.yaml";
    std::ofstream(config) << text;
  }
  ~SecureFiles() { std::filesystem::remove_all(dir); }
  SecureFiles(const SecureFiles&) = delete;
  SecureFiles& operator=(const SecureFiles&) = delete;

  [[nodiscard]] client::ChannelOptions as(const std::string& identity) const {
    client::ChannelOptions o;
    o.ca_file = (dir / "pki/ca.pem").string();
    if (!identity.empty()) o.token_file = (dir / (identity + ".token")).string();
    return o;
  }
};

/// Status codes an attack got back, by name.
class Outcomes {
 public:
  void add(grpc::StatusCode code) {
    std::lock_guard lock(mutex_);
    ++counts_[api::codeName(code)];
    ++total_;
  }
  [[nodiscard]] int count(const std::string& code) const {
    std::lock_guard lock(mutex_);
    const auto it = counts_.find(code);
    return it == counts_.end() ? 0 : it->second;
  }
  [[nodiscard]] int total() const {
    std::lock_guard lock(mutex_);
    return total_;
  }
  [[nodiscard]] std::string summary() const {
    std::lock_guard lock(mutex_);
    std::string s;
    for (const auto& [code, n] : counts_) s += (s.empty() ? "" : ", ") + code + " " + std::to_string(n);
    return s;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, int> counts_;
  int total_ = 0;
};

/// A 40 m forest at `resolution`, start and goal clear (the attackers' world).
inline CostMap attackForest(double resolution = 0.2) {
  ForestOptions o;
  o.width_m = 40.0;
  o.height_m = 40.0;
  o.resolution = resolution;
  o.tree_cover = 0.05;
  o.seed = 11;
  o.keep_clear = {{4.0, 20.0, 3.0}, {36.0, 20.0, 3.0}};
  return generateForest(o);
}

/// Opens a stream, says hello, closes it: `count` times or until stopped.
inline void openAndCloseStreams(const std::string& address, const client::ChannelOptions& options,
                                const std::string& robot_id, int count, const std::atomic<bool>& stop,
                                Outcomes& out) {
  client::Client c(address, options);
  for (int k = 0; k < count && !stop; ++k) {
    std::unique_ptr<client::Session> s;
    const auto st = c.tryNavigate(robot_id, "default", s, {}, std::chrono::seconds(10));
    out.add(st.code);
    if (s) (void)s->close();
  }
}

/// Writes cycle requests asking for the search sets and never reads an answer.
inline void neverRead(const std::string& address, const client::ChannelOptions& options,
                      const std::string& robot_id, const std::atomic<bool>& stop, Outcomes& out) {
  auto channel = client::makeChannel(address, options);
  auto stub = v1::Planner::NewStub(channel);
  grpc::ClientContext ctx;
  addToken(ctx, options);
  auto stream = stub->Navigate(&ctx);
  std::vector<v1::ClientMessage> world(4);
  world[0].mutable_hello()->set_robot_id(robot_id);
  api::toMessage(attackForest(), *world[1].mutable_map());
  api::toMessage(RobotState{{4.0, 20.0, 0.0}, 0.0}, *world[2].mutable_state());
  api::toMessage(Pose2{36.0, 20.0, 0.0}, *world[3].mutable_goal()->mutable_pose());
  for (const auto& m : world) (void)stream->Write(m);
  std::thread writer([&] {
    for (std::uint64_t k = 1; !stop; ++k) {
      v1::ClientMessage m;
      m.set_sequence(k);
      m.mutable_cycle()->set_record_search_sets(true);
      if (!stream->Write(m)) return;  // blocks in flow control once the server stops reading
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ctx.TryCancel();
  writer.join();
  out.add(stream->Finish().error_code());
}

/// A session whose every map has a new resolution (0.2 m plus a growing few micrometres, and
/// coarser ones), each followed by a cycle: table builds for every one if the cache let it.
inline void churnResolutions(const std::string& address, const client::ChannelOptions& options,
                             const std::string& robot_id, const std::atomic<bool>& stop, Outcomes& out) {
  client::Client c(address, options);
  std::unique_ptr<client::Session> s;
  if (auto st = c.tryNavigate(robot_id, "default", s, {}, std::chrono::seconds(10)); !st.ok()) {
    out.add(st.code);
    return;
  }
  const CostMap base = attackForest();
  (void)s->sendState({{4.0, 20.0, 0.0}, 0.0});
  (void)s->sendGoal({36.0, 20.0, 0.0}, 1);
  for (int k = 0; !stop; ++k) {
    GridInfo info = base.info();
    info.resolution = k % 3 == 0 ? 0.2 + 1e-6 * k : 0.2 + 0.01 * (k % 7);
    CostMap map(info, base.cells());
    (void)s->sendMap(map);
    client::CycleOptions cycle;
    cycle.deadline_ms = 500.0;
    const auto r = s->cycle(cycle, std::chrono::seconds(30));
    out.add(r.status.code);
    if (s->ended()) return;
  }
}

/// Messages over the server's size limit, truncated and garbled frames, nonsense fields.
inline void malformed(const std::string& address, const client::ChannelOptions& options,
                      const std::string& robot_id, const std::atomic<bool>& stop, Outcomes& out) {
  auto channel = client::makeChannel(address, options);
  auto stub = v1::Planner::NewStub(channel);
  for (int k = 0; !stop; ++k) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    addToken(ctx, options);
    auto stream = stub->Navigate(&ctx);
    v1::ClientMessage hello;
    hello.mutable_hello()->set_robot_id(robot_id);
    (void)stream->Write(hello);
    v1::ClientMessage m;
    switch (k % 4) {
      case 0:  // a map that claims more cells than it has
        m.mutable_map()->mutable_info()->set_width(300);
        m.mutable_map()->mutable_info()->set_height(3);
        m.mutable_map()->mutable_info()->set_resolution(0.2);
        m.mutable_map()->set_cells(std::string(100, '\0'));
        break;
      case 1:  // a patch before any map
        m.mutable_patch()->set_width(4);
        m.mutable_patch()->set_height(4);
        m.mutable_patch()->set_cells(std::string(16, '\0'));
        break;
      case 2:  // a state far off any map with an absurd speed
        m.mutable_state()->mutable_pose()->set_x(1e300);
        m.mutable_state()->set_speed(-1e48);
        break;
      default:  // over max_message_bytes (64 MiB)
        m.mutable_map()->set_cells(std::string(65U << 20, '\x10'));
        break;
    }
    (void)stream->Write(m);
    (void)stream->WritesDone();
    v1::ServerMessage answer;
    while (stream->Read(&answer)) {
      if (answer.has_error()) out.add(static_cast<grpc::StatusCode>(answer.error().code()));
    }
    out.add(stream->Finish().error_code());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// Calls every method without credentials (or with a made-up token).
inline void noCredentials(const std::string& address, client::ChannelOptions options,
                          const std::atomic<bool>& stop, Outcomes& out) {
  options.token_file.clear();
  client::Client anonymous(address, options);
  client::Client forged(client::makeChannel(address, options), "forged-token");
  for (int k = 0; !stop; ++k) {
    client::Client& c = k % 2 == 0 ? anonymous : forged;
    v1::ListProfilesResponse profiles;
    out.add(c.listProfiles(profiles, std::chrono::seconds(5)).code);
    v1::PlanResponse plan;
    out.add(c.plan(v1::PlanRequest{}, plan, std::chrono::seconds(5)).code);
    std::unique_ptr<client::Session> s;
    out.add(c.tryNavigate("steady", "default", s, {}, std::chrono::seconds(5)).code);
  }
}

/// A robot that says hello under another robot's id, again and again.
inline void takeOver(const std::string& address, const client::ChannelOptions& thief,
                     const std::string& victim_id, const std::atomic<bool>& stop, Outcomes& out) {
  client::Client c(address, thief);
  while (!stop) {
    std::unique_ptr<client::Session> s;
    out.add(c.tryNavigate(victim_id, "default", s, {}, std::chrono::seconds(5)).code);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace tseasl::test
