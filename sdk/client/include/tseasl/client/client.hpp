#pragma once
// The C++ client of the tseasl planning service.
//
//   tseasl::client::Client client("127.0.0.1:50051");
//   auto session = client.navigate("warthog-1", "default");   // opens the Navigate stream
//   session->sendMap(map);  session->sendState(state);  session->sendGoal(goal);
//   auto outcome = session->cycle();                          // one planning cycle
//   if (outcome.ok()) follow(outcome.result.selected());
//
// Session keeps the latest map (with patches applied), state and goal it sent and the last
// trajectory the server selected, so that after a server restart, a failover or a drain it
// resumes: resume() (or, with SessionOptions::auto_resume, the next cycle by itself) opens a new
// stream on the same or another of the client's addresses with a resume record in its hello, and
// resends them; the new server's first cycle arbitrates against the trajectory the robot follows.
// All calls are thread-safe, except that resume() and reconnect() must not run while another
// thread uses the same session.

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

/// How a session finds a server again after its stream ended: rounds over the client's addresses
/// (the one that failed last), each hello waiting for its connection (wait-for-ready) up to
/// attempt_timeout, with exponential backoff and jitter between rounds.
struct ResumePolicy {
  std::chrono::milliseconds initial_backoff{100};
  std::chrono::milliseconds max_backoff{2000};
  double multiplier = 2.0;
  double jitter = 0.2;  ///< each wait is scaled by a random factor in [1 - jitter, 1 + jitter]
  std::chrono::milliseconds attempt_timeout{2000};  ///< per hello, connecting included
  std::chrono::milliseconds give_up_after{30000};   ///< resume() fails after this long
};

/// What a session tells the server about the robot in its hello, and how it resumes.
struct SessionOptions {
  SessionOptions() = default;
  SessionOptions(MotionFilter m) : motions(m) {}  // NOLINT(google-explicit-constructor): {{reverse, turn}}
  /// The skid-steer motions the robot's local planner can follow: with both false (the default,
  /// as for every client that predates them) its plans only drive forward.
  MotionFilter motions{false, false};
  /// cycle() and cycleWith() resume by themselves (resume() with `resume`) when the stream has
  /// ended for a reason worth retrying (isResumable), before they send or, when it ends while they
  /// wait, then they request the cycle once more on the new stream (CycleOutcome::retried).
  bool auto_resume = false;
  ResumePolicy resume;
};

/// Whether a stream's end is worth resuming after (a server gone, draining, overloaded, a broken
/// connection), as opposed to a refusal that would only repeat (bad hello, unknown profile, no
/// permission, replaced by a newer stream of the same robot).
[[nodiscard]] bool isResumable(const CallStatus& status);

/// The server's error about one message the client sent (a map, patch, state, goal, cycle).
struct MessageErrorReport {
  std::uint64_t sequence = 0;  ///< the message's sequence number (what its send returned)
  CallStatus status;           ///< code, field at fault, message
};

struct Endpoint;

struct CycleOutcome {
  CallStatus status;
  v1::CycleResult result;  ///< when status.ok()
  /// Errors the server answered to earlier messages (a refused map or patch, a state off the map)
  /// that arrived while this cycle was awaited: the cycle ran without what they refused.
  std::vector<MessageErrorReport> message_errors;
  /// With auto_resume: the stream ended before the answer came, and the cycle ran again on the
  /// resumed stream (the answer is late by the time the resume took, not lost).
  bool retried = false;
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
  /// One round over the client's addresses: re-opens the stream with the same robot id and
  /// profile, a resume record when the server had selected a trajectory, and resends map, state
  /// and goal. `timeout` bounds each hello (connecting included).
  CallStatus reconnect(std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// reconnect() in rounds with the policy's backoff and jitter until it succeeds, the status is
  /// not resumable, or give_up_after has passed.
  CallStatus resume(const ResumePolicy& policy);
  /// The policy of this session's options.
  CallStatus resume() { return resume(options_.resume); }
  /// How many times this session has resumed on a new stream.
  [[nodiscard]] std::uint64_t resumes() const;
  /// The address of the server the stream is open to (one of the client's).
  [[nodiscard]] std::string address() const;
  /// What a resume would carry: the last selected trajectory, its goal id and cycle number
  /// (nullopt without one, e.g. before the first cycle or after no path).
  [[nodiscard]] std::optional<v1::ResumeRecord> resumeRecord() const;
  /// Half-closes the stream and waits for the server to end it.
  CallStatus close();

 private:
  friend class Client;
  Session(std::shared_ptr<const std::vector<Endpoint>> endpoints, std::string robot_id, std::string profile,
          SessionOptions options, std::string authorization);
  /// Opens a stream on endpoint `index` and waits up to `timeout` for the hello's answer.
  CallStatus open(std::size_t index, std::chrono::milliseconds timeout);
  /// The reader thread: writes the hello (which may wait for the connection), then reads.
  void readLoop(v1::ClientMessage hello);
  /// auto_resume is on and the stream has ended for a reason worth resuming after.
  bool endedResumably();
  /// Resumes first when endedResumably(); the status of that.
  CallStatus resumeIfEnded();
  /// Remembers a cycle result's selected trajectory for the resume record; mutex_ held.
  void rememberResultLocked(const v1::ServerMessage& message);
  CallStatus write(v1::ClientMessage& message, bool more_follow = false);
  void shutdownStream();
  static void fillCycleRequest(const CycleOptions& options, v1::CycleRequest& request);
  /// Keeps the client's copy of the map (resent on reconnect) as the server's; mutex_ held.
  void rememberPatchLocked(const MapPatch& patch);
  /// The outcome of a cycle whose request could not be written: the stream broke. gRPC fails the
  /// write a few milliseconds before the reader has the stream's status, so this waits for that
  /// status (at most `timeout` and the policy's attempt_timeout; without one by then the stream
  /// counts as ended, UNAVAILABLE), and auto_resume can resume in the same cycle instead of
  /// leaving the robot a period without an answer.
  CycleOutcome endedOutcome(std::chrono::milliseconds timeout);

  std::shared_ptr<const std::vector<Endpoint>> endpoints_;
  std::size_t endpoint_ = 0;   ///< the one the stream is (or was last) open to
  std::string authorization_;  ///< "Bearer <token>" or ""
  std::string robot_id_;
  std::string profile_;
  SessionOptions options_;
  v1::HelloAck ack_;

  mutable std::mutex write_mutex_;  // one writer at a time; also guards the stream's replacement
  std::unique_ptr<grpc::ClientContext> context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::ClientMessage, v1::ServerMessage>> stream_;
  std::thread reader_;
  bool writes_done_ = false;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool opening_ = false;  ///< the hello is on its way: no other write until it is answered
  std::deque<v1::ServerMessage> inbox_;
  std::optional<v1::HelloAck> hello_;
  std::optional<CallStatus> ended_;
  std::uint64_t sequence_ = 0;

  // What reconnect() resends.
  std::optional<CostMap> map_;
  std::optional<RobotState> state_;
  std::optional<std::pair<Pose2, std::uint64_t>> goal_;
  std::uint64_t goal_sequence_ = 0;  ///< the sequence of the goal message that set goal_
  // The resume record: the last trajectory selected for goal_, and the last cycle number.
  std::optional<v1::Trajectory> selected_;
  std::uint64_t last_cycle_ = 0;
  std::uint64_t resumes_ = 0;
};

/// One server address of a client, with its channel.
struct Endpoint {
  std::string address;
  std::shared_ptr<grpc::Channel> channel;
  std::shared_ptr<v1::Planner::Stub> stub;
};

/// The addresses in a --server value: "host:port" or several, comma-separated
/// ("10.0.0.1:50051,10.0.0.2:50051"); a gRPC target with a scheme ("dns:///planner:50051",
/// "ipv4:...", "unix:...") is one address.
[[nodiscard]] std::vector<std::string> splitAddresses(const std::string& addresses);

class Client {
 public:
  /// `address`: one address or several (splitAddresses). A DNS name resolving to several hosts
  /// connects to the first that answers (gRPC's pick_first); a list makes sessions resume on the
  /// next address when one fails.
  explicit Client(const std::string& address, const ChannelOptions& options = {});
  explicit Client(const std::vector<std::string>& addresses, const ChannelOptions& options = {});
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
  /// Waits until a channel connects (for a server that is starting).
  bool waitForConnected(std::chrono::milliseconds timeout);

  /// The channel of the first address (of the first connected one, for several).
  [[nodiscard]] std::shared_ptr<grpc::Channel> channel() const { return endpoint().channel; }

 private:
  void authorize(grpc::ClientContext& context) const;
  /// The first connected address's index (0 when none is).
  [[nodiscard]] std::size_t connectedIndex() const;
  [[nodiscard]] const Endpoint& endpoint() const;

  std::shared_ptr<const std::vector<Endpoint>> endpoints_;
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
