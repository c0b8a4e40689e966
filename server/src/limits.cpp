#include "limits.hpp"

#include <algorithm>
#include <cmath>

namespace tseasl::server {

IdentityLimiter::IdentityLimiter(LimitOptions options, std::size_t largest_message_bytes,
                                 std::size_t max_tracked)
    : options_(options),
      message_capacity_(std::max(1.0, 2.0 * options.messages_per_s)),
      byte_capacity_(std::max(options.bytes_per_s, static_cast<double>(largest_message_bytes))),
      max_tracked_(std::max<std::size_t>(1, max_tracked)) {}

void IdentityLimiter::refillLocked(State& s, SteadyClock::time_point now) const {
  const double dt = std::chrono::duration<double>(now - s.refilled).count();
  s.refilled = now;
  if (dt <= 0.0) return;
  s.messages = std::min(message_capacity_, s.messages + dt * options_.messages_per_s);
  s.bytes = std::min(byte_capacity_, s.bytes + dt * options_.bytes_per_s);
}

bool IdentityLimiter::idleLocked(const State& s) const {
  return s.streams == 0 && s.messages >= message_capacity_ && s.bytes >= byte_capacity_;
}

IdentityLimiter::State& IdentityLimiter::stateLocked(const std::string& key, SteadyClock::time_point now) {
  auto it = states_.find(key);
  if (it != states_.end()) {
    refillLocked(it->second, now);
    return it->second;
  }
  if (states_.size() >= max_tracked_) {
    // Drop what a new key would equal (idle, full buckets); failing that the stream-less key
    // refilled longest ago.
    auto victim = states_.end();
    for (auto s = states_.begin(); s != states_.end(); ++s) {
      refillLocked(s->second, now);
      if (idleLocked(s->second)) {
        victim = s;
        break;
      }
      if (s->second.streams == 0 && (victim == states_.end() || s->second.refilled < victim->second.refilled))
        victim = s;
    }
    if (victim != states_.end()) states_.erase(victim);
  }
  State fresh;
  fresh.messages = message_capacity_;
  fresh.bytes = byte_capacity_;
  fresh.refilled = now;
  return states_.emplace(key, fresh).first->second;
}

LimitRefusal IdentityLimiter::openStream(const std::string& key) {
  std::lock_guard lock(mutex_);
  State& s = stateLocked(key, SteadyClock::now());
  if (options_.streams > 0 && s.streams >= options_.streams) {
    return {"streams", "'" + key + "' already has " + std::to_string(s.streams) +
                           " open Navigate streams (server.limits.streams)"};
  }
  ++s.streams;
  return {};
}

void IdentityLimiter::closeStream(const std::string& key) {
  std::lock_guard lock(mutex_);
  const auto it = states_.find(key);
  if (it != states_.end() && it->second.streams > 0) --it->second.streams;
}

LimitRefusal IdentityLimiter::admit(const std::string& key, std::size_t bytes) {
  std::lock_guard lock(mutex_);
  State& s = stateLocked(key, SteadyClock::now());
  if (options_.messages_per_s > 0.0 && s.messages < 1.0) {
    return {"messages_per_s", "'" + key + "' sends more than " +
                                  std::to_string(std::lround(options_.messages_per_s)) +
                                  " messages per second (server.limits.messages_per_s)"};
  }
  const auto b = static_cast<double>(bytes);
  if (options_.bytes_per_s > 0.0 && s.bytes < b) {
    return {"bytes_per_s", "'" + key + "' sends more than " +
                               std::to_string(std::lround(options_.bytes_per_s)) +
                               " bytes per second (server.limits.bytes_per_s)"};
  }
  if (options_.messages_per_s > 0.0) s.messages -= 1.0;
  if (options_.bytes_per_s > 0.0) s.bytes -= b;
  return {};
}

std::size_t IdentityLimiter::tracked() const {
  std::lock_guard lock(mutex_);
  return states_.size();
}

}  // namespace tseasl::server
