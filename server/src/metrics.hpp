#pragma once
// The server's Prometheus metrics (prometheus-cpp): sessions and the memory their planners keep,
// cycles, cycle latency, decisions by route, heuristic searches by kind, errors by code, failed
// tasks. Served on `server.metrics_listen` when set.

#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace tseasl::server {

class Metrics {
 public:
  /// `listen` empty: metrics are counted but not served. Throws when the address cannot be bound.
  explicit Metrics(const std::string& listen);

  void sessionOpened() { sessions_->Increment(); }
  void sessionClosed() { sessions_->Decrement(); }
  void cycleDone(double latency_ms, const std::string& route);
  void error(const std::string& code);
  /// A call refused by authentication or authorization: code UNAUTHENTICATED or PERMISSION_DENIED.
  void authRefused(const std::string& code, const std::string& method);
  /// A message, call or stream refused by a per-identity limit: messages_per_s, bytes_per_s, streams.
  void limitRefused(const std::string& limit);
  /// A repair failed with an error (its status code's name), not for want of a way round.
  void repairFailed(const std::string& code);
  /// How a cycle's heuristic search began ("new", "kept", "repaired"; others are not counted).
  void heuristicSearch(const std::string& kind);
  /// A session's planner now keeps `delta` bytes more (negative: fewer) between cycles.
  void sessionBytes(double delta) { session_bytes_->Increment(delta); }
  /// An exception escaped a task on the worker pool (caught there).
  void taskFailed() { task_failures_->Increment(); }
  /// The address actually bound ("" when not served).
  [[nodiscard]] std::string boundAddress() const;

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  prometheus::Gauge* sessions_ = nullptr;
  prometheus::Gauge* session_bytes_ = nullptr;
  prometheus::Family<prometheus::Counter>* heuristic_searches_ = nullptr;
  prometheus::Counter* cycles_ = nullptr;
  prometheus::Counter* task_failures_ = nullptr;
  prometheus::Histogram* latency_ = nullptr;
  prometheus::Family<prometheus::Counter>* routes_ = nullptr;
  prometheus::Family<prometheus::Counter>* errors_ = nullptr;
  std::mutex mutex_;  // Family::Add is thread-safe; the cache below is not
  prometheus::Family<prometheus::Counter>* auth_refusals_ = nullptr;
  prometheus::Family<prometheus::Counter>* limit_refusals_ = nullptr;
  prometheus::Family<prometheus::Counter>* repair_failures_ = nullptr;
  /// Counters by label set; the labels come from fixed sets (codes, methods, limit names).
  std::map<std::pair<prometheus::Family<prometheus::Counter>*, prometheus::Labels>, prometheus::Counter*>
      labelled_;
  void incrementLabelled(prometheus::Family<prometheus::Counter>& family, const prometheus::Labels& labels);
};

}  // namespace tseasl::server
