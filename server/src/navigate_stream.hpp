#pragma once
// One robot's Navigate stream: reads client messages in order and applies them to its Session,
// runs cycle requests on the worker pool (at most one running; later ones coalesce into one
// pending request, latest wins), writes results one at a time, and ends the stream with a status.
//
// Lifetime: owned by shared_ptrs (its own, released in OnDone, and one per queued cycle), so a
// cycle that finishes after the stream ended still has a valid object to report to.

#include "planner_service.hpp"
#include "session.hpp"

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>

namespace tseasl::server {

class NavigateStream final : public grpc::ServerBidiReactor<v1::ClientMessage, v1::ServerMessage>,
                             public std::enable_shared_from_this<NavigateStream> {
 public:
  static NavigateStream* start(PlannerService& service, grpc::CallbackServerContext* context);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

  /// Another stream with the same robot id took over: end this one with ABORTED.
  void endReplaced();
  /// The server drains: end after the running cycle with UNAVAILABLE.
  void drain();
  /// The authenticated identity that opened the stream ("" with authentication off); set before
  /// the stream reads anything and never changed.
  [[nodiscard]] const std::string& identity() const { return caller_.identity; }

 private:
  NavigateStream(PlannerService& service, grpc::CallbackServerContext* context);

  void handleHello(const v1::ClientMessage& message);
  void handleCycleLocked(const v1::CycleRequest& request, std::uint64_t sequence);
  void startCycleLocked(const v1::CycleRequest& request, std::uint64_t sequence, std::uint32_t coalesced);
  void runCycle(const CycleJob& job, std::uint32_t coalesced);
  void sendErrorLocked(std::uint64_t sequence, const MessageError& error);
  void enqueueLocked(v1::ServerMessage message);
  /// Starts the next read, unless kMaxOutgoing answers wait for the client to read them.
  void readNextLocked();
  void finishLocked(const grpc::Status& status);
  [[nodiscard]] std::string tag() const;  ///< "[robot]" for the logs

  PlannerService& service_;
  grpc::CallbackServerContext* context_;
  Caller caller_;
  std::string limit_key_;                 ///< the limits' key once the hello opened a stream slot; "" before
  std::shared_ptr<NavigateStream> self_;  ///< keeps the stream alive until OnDone

  std::mutex mutex_;
  v1::ClientMessage incoming_;
  std::deque<v1::ServerMessage> outgoing_;
  /// The most answers queued for a client before the stream stops reading its messages.
  static constexpr std::size_t kMaxOutgoing = 8;
  bool read_paused_ = false;  ///< no read outstanding: outgoing_ is full
  bool writing_ = false;
  bool read_closed_ = false;
  std::optional<grpc::Status> finish_;  ///< set once; sent when the writes have drained
  bool finish_sent_ = false;
  bool draining_ = false;
  std::string robot_id_;
  std::uint64_t hello_sequence_ = 0;  ///< errors about the hello (its resume record) carry it
  std::unique_ptr<Session> session_;
  bool cycle_running_ = false;
  double context_bytes_ = 0.0;  ///< what its planner reported keeping after the last cycle
  struct Pending {
    v1::CycleRequest request;
    std::uint64_t sequence = 0;
    std::uint32_t coalesced = 0;
  };
  std::optional<Pending> pending_;
  std::atomic<bool> cancel_{false};
};

}  // namespace tseasl::server
