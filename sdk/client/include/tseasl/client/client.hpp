#pragma once
// The C++ client of the tseasl planning service.
//
//   tseasl::client::Client client("127.0.0.1:50051");
//   auto session = client.navigate("warthog-1", "default");   // opens the Navigate stream
//   session->sendMap(map);  session->sendState(state);  session->sendGoal(goal);
//   auto outcome = session->cycle();                          // one planning cycle
//   if (outcome.ok()) follow(outcome.result.selected());
//
// Session keeps the latest map (with patches applied), state and goal it sent, so reconnect()
// re-opens the stream after a server restart and resends them. All calls are thread-safe.

#include "tseasl/api/convert.hpp"
#include "tseasl/v1/planning.grpc.pb.h"

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace tseasl::client {

/// A gRPC status, or a per-message error the server answered in the stream. Not to be ignored:
/// a send that failed means the stream has ended.
struct [[nodiscard]] CallStatus {
  grpc::StatusCode code = grpc::StatusCode::OK;
  std::string field;  ///< for per-message errors: the field at fault
  std::string message;
  [[nodiscard]] bool ok() const { return code == grpc::StatusCode::OK; }
  [[nodiscard]] std::string toString() const;
};

struct CycleOptions {
  double deadline_ms = 0.0;          ///< 0: the search space's own budget
  std::uint64_t max_expansions = 0;  ///< 0: no cap
  bool record_search_sets = false;
};

/// How the client reaches the server: plaintext (the default, for loopback and trusted
/// networks), TLS, mutual TLS, and a bearer token.
struct ChannelOptions {
  bool tls = false;         ///< TLS, trusting the system's CA roots unless ca_file is set
  std::string ca_file;      ///< PEM CA bundle the server's certificate must chain to (implies TLS)
  std::string cert_file;    ///< PEM client certificate for mutual TLS (with key_file; implies TLS)
  std::string key_file;     ///< PEM private key of cert_file
  std::string token_file;   ///< a file holding the bearer token sent as "authorization: Bearer ..."
  std::string server_name;  ///< the name to check the server's certificate against, if not the host's
  [[nodiscard]] bool secure() const { return tls || !ca_file.empty() || !cert_file.empty(); }
};

/// A channel for `address` with these options; throws ClientError (INVALID_ARGUMENT) naming an
/// unreadable file or an inconsistent choice.
[[nodiscard]] std::shared_ptr<grpc::Channel> makeChannel(const std::string& address,
                                                         const ChannelOptions& options = {});

/// What a session tells the server about the robot in its hello.
struct SessionOptions {
  /// The skid-steer motions the robot's local planner can follow: with both false (the default,
  /// as for every client that predates them) its plans only drive forward.
  MotionFilter motions{false, false};
};

/// The server's error about one message the client sent (a map, patch, state, goal, cycle).
struct MessageErrorReport {
  std::uint64_t sequence = 0;  ///< the message's sequence number (what its send returned)
  CallStatus status;           ///< code, field at fault, message
};

struct CycleOutcome {
  CallStatus status;
  v1::CycleResult result;  ///< when status.ok()
  /// Errors the server answered to earlier messages (a refused map or patch, a state off the map)
  /// that arrived while this cycle was awaited: the cycle ran without what they refused.
  std::vector<MessageErrorReport> message_errors;
  [[nodiscard]] bool ok() const { return status.ok(); }
};

class Session {
 public:
  ~Session();  ///< closes the stream
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  [[nodiscard]] const v1::HelloAck& helloAck() const { return ack_; }
  [[nodiscard]] const std::string& robotId() const { return robot_id_; }

  /// Sending fails (UNAVAILABLE) once the stream has ended; see ended() and reconnect().
  CallStatus sendMap(const CostMap& map);
  /// Writes the patch into the client's copy of the map and sends it.
  /// `more_follow`: let gRPC hold the message until the next write (one flush for several).
  CallStatus sendPatch(const MapPatch& patch, bool more_follow = false);
  CallStatus sendState(const RobotState& state, bool more_follow = false);
  CallStatus sendGoal(const Pose2& goal, std::uint64_t goal_id = 0);
  /// Sends a raw message (for tests of malformed input); returns its sequence number.
  std::uint64_t sendRaw(v1::ClientMessage message);

  /// Requests a cycle and waits for its result (or for a later one that answers it after
  /// coalescing), an error about it, or the end of the stream.
  CycleOutcome cycle(const CycleOptions& options = {},
                     std::chrono::milliseconds timeout = std::chrono::seconds(60));
  /// Requests a cycle without waiting; returns its sequence number (0 when the stream ended).
  std::uint64_t requestCycle(const CycleOptions& options = {});
  /// One planning cycle in one message: the patch (if any) and the state travel inside the cycle
  /// request (CycleRequest.patch / .state), then the result is awaited.
  CycleOutcome cycleWith(const MapPatch* patch, const RobotState& state, const CycleOptions& options = {},
                         std::chrono::milliseconds timeout = std::chrono::seconds(60));
  /// The next server message (result or error) after the hello, or nullopt at the timeout or the
  /// end of the stream.
  std::optional<v1::ServerMessage> next(std::chrono::milliseconds timeout);
  /// Waits for the answer to `sequence`: a result with sequence >= it, or an error about it.
  CycleOutcome waitFor(std::uint64_t sequence, std::chrono::milliseconds timeout);

  /// The stream's final status once it has ended (e.g. ABORTED when replaced).
  [[nodiscard]] std::optional<CallStatus> ended();
  /// Waits up to `timeout` for the stream to end.
  std::optional<CallStatus> waitEnded(std::chrono::milliseconds timeout);
  /// Re-opens the stream with the same robot id and profile and resends map, state and goal.
  CallStatus reconnect(std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// Half-closes the stream and waits for the server to end it.
  CallStatus close();

 private:
  friend class Client;
  Session(std::shared_ptr<v1::Planner::Stub> stub, std::string robot_id, std::string profile,
          SessionOptions options, std::string authorization);
  CallStatus open(std::chrono::milliseconds timeout);
  void readLoop();
  CallStatus write(v1::ClientMessage& message, bool more_follow = false);
  void shutdownStream();
  static void fillCycleRequest(const CycleOptions& options, v1::CycleRequest& request);
  /// Keeps the client's copy of the map (resent on reconnect) as the server's; mutex_ held.
  void rememberPatchLocked(const MapPatch& patch);
  CycleOutcome endedOutcome();

  std::shared_ptr<v1::Planner::Stub> stub_;
  std::string authorization_;  ///< "Bearer <token>" or ""
  std::string robot_id_;
  std::string profile_;
  SessionOptions options_;
  v1::HelloAck ack_;

  std::mutex write_mutex_;  // one writer at a time; also guards the stream's replacement
  std::unique_ptr<grpc::ClientContext> context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::ClientMessage, v1::ServerMessage>> stream_;
  std::thread reader_;
  bool writes_done_ = false;

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<v1::ServerMessage> inbox_;
  std::optional<v1::HelloAck> hello_;
  std::optional<CallStatus> ended_;
  std::uint64_t sequence_ = 0;

  // What reconnect() resends.
  std::optional<CostMap> map_;
  std::optional<RobotState> state_;
  std::optional<std::pair<Pose2, std::uint64_t>> goal_;
};

class Client {
 public:
  explicit Client(const std::string& address, const ChannelOptions& options = {});
  /// `token`: the bearer token to send with every call ("" for none).
  explicit Client(std::shared_ptr<grpc::Channel> channel, std::string token = {});

  /// Opens a Navigate session; throws ClientError with the server's status when refused.
  [[nodiscard]] std::unique_ptr<Session> navigate(
      const std::string& robot_id, const std::string& profile = "default", const SessionOptions& options = {},
      std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// The same, returning the status instead of throwing.
  CallStatus tryNavigate(const std::string& robot_id, const std::string& profile,
                         std::unique_ptr<Session>& session, const SessionOptions& options = {},
                         std::chrono::milliseconds timeout = std::chrono::seconds(10));

  CallStatus plan(const v1::PlanRequest& request, v1::PlanResponse& response,
                  std::chrono::milliseconds timeout = std::chrono::seconds(60));
  CallStatus listProfiles(v1::ListProfilesResponse& response,
                          std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// grpc.health.v1 status of the whole server: true when SERVING.
  CallStatus health(bool& serving, std::chrono::milliseconds timeout = std::chrono::seconds(5));
  /// Waits until the channel connects (for a server that is starting).
  bool waitForConnected(std::chrono::milliseconds timeout);

  [[nodiscard]] const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }

 private:
  void authorize(grpc::ClientContext& context) const;

  std::shared_ptr<grpc::Channel> channel_;
  std::shared_ptr<v1::Planner::Stub> stub_;
  std::string authorization_;  ///< "Bearer <token>" or ""
};

class ClientError : public std::runtime_error {
 public:
  explicit ClientError(CallStatus status)
      : std::runtime_error(status.toString()), status_(std::move(status)) {}
  [[nodiscard]] const CallStatus& status() const { return status_; }

 private:
  CallStatus status_;
};

}  // namespace tseasl::client
