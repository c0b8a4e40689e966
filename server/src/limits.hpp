#pragma once
// Per-identity limits (server.limits): messages per second, bytes per second and open streams.
// Rates are token buckets that hold two seconds of messages and a second of bytes (at least one
// largest message), so a robot's bursts (a map, then patches) pass and a flood does not.
//
// The key is the caller's identity; with authentication off, a stream's robot id and a Plan
// call's peer host. At most `max_tracked` keys are kept: one with no open stream whose buckets
// are full is the same as a new one and is dropped first.

#include "tseasl/core/stop_condition.hpp"

#include <cstddef>
#include <map>
#include <mutex>
#include <string>

namespace tseasl::server {

struct LimitOptions {
  double messages_per_s = 200.0;            ///< 0: unlimited
  double bytes_per_s = 64.0 * 1024 * 1024;  ///< 0: unlimited
  int streams = 8;                          ///< open Navigate streams per identity; 0: unlimited
};

/// Empty when admitted; otherwise the limit (messages_per_s, bytes_per_s, streams) and why.
struct LimitRefusal {
  std::string limit;
  std::string message;
  [[nodiscard]] bool refused() const { return !limit.empty(); }
};

class IdentityLimiter {
 public:
  IdentityLimiter(LimitOptions options, std::size_t largest_message_bytes, std::size_t max_tracked = 4096);

  /// Counted, or refused: the identity has `streams` open.
  [[nodiscard]] LimitRefusal openStream(const std::string& key);
  void closeStream(const std::string& key);
  /// Counted, or refused: a message of `bytes` now would exceed a rate.
  [[nodiscard]] LimitRefusal admit(const std::string& key, std::size_t bytes);
  [[nodiscard]] std::size_t tracked() const;

 private:
  struct State {
    double messages = 0.0;  ///< tokens left
    double bytes = 0.0;
    int streams = 0;
    SteadyClock::time_point refilled;
  };
  State& stateLocked(const std::string& key, SteadyClock::time_point now);
  void refillLocked(State& s, SteadyClock::time_point now) const;
  [[nodiscard]] bool idleLocked(const State& s) const;

  LimitOptions options_;
  double message_capacity_;
  double byte_capacity_;
  std::size_t max_tracked_;
  mutable std::mutex mutex_;
  std::map<std::string, State> states_;
};

}  // namespace tseasl::server
