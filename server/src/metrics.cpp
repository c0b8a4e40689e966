#include "metrics.hpp"

namespace tseasl::server {

Metrics::Metrics(const std::string& listen) : registry_(std::make_shared<prometheus::Registry>()) {
  sessions_ = &prometheus::BuildGauge()
                   .Name("tseasl_sessions")
                   .Help("Open Navigate sessions")
                   .Register(*registry_)
                   .Add({});
  session_bytes_ = &prometheus::BuildGauge()
                        .Name("tseasl_session_bytes")
                        .Help(
                            "Bytes the open sessions' planners keep between cycles (search records, "
                            "distance fields, heuristics), as their last cycles reported")
                        .Register(*registry_)
                        .Add({});
  heuristic_searches_ = &prometheus::BuildCounter()
                             .Name("tseasl_heuristic_searches_total")
                             .Help(
                                 "Cycles by how their heuristic search began: new, kept (same map) or "
                                 "repaired (the last one, where the map changed)")
                             .Register(*registry_);
  cycles_ = &prometheus::BuildCounter()
                 .Name("tseasl_cycles_total")
                 .Help("Planning cycles answered")
                 .Register(*registry_)
                 .Add({});
  task_failures_ =
      &prometheus::BuildCounter()
           .Name("tseasl_task_failures_total")
           .Help("Exceptions that escaped a task on the worker pool (caught; the server goes on)")
           .Register(*registry_)
           .Add({});
  latency_ =
      &prometheus::BuildHistogram()
           .Name("tseasl_cycle_latency_ms")
           .Help("Planning cycle latency from request to result, ms")
           .Register(*registry_)
           .Add({}, prometheus::Histogram::BucketBoundaries{5, 10, 25, 50, 100, 250, 500, 1000, 2500, 5000});
  routes_ = &prometheus::BuildCounter()
                 .Name("tseasl_decisions_total")
                 .Help("Arbitration decisions by route")
                 .Register(*registry_);
  errors_ = &prometheus::BuildCounter()
                 .Name("tseasl_errors_total")
                 .Help("Errors answered, by gRPC status code")
                 .Register(*registry_);
  auth_refusals_ = &prometheus::BuildCounter()
                        .Name("tseasl_auth_refusals_total")
                        .Help(
                            "Calls refused by authentication (UNAUTHENTICATED) or authorization "
                            "(PERMISSION_DENIED), by code and method")
                        .Register(*registry_);
  limit_refusals_ = &prometheus::BuildCounter()
                         .Name("tseasl_limit_refusals_total")
                         .Help("Messages, calls or streams refused by a per-identity limit (server.limits)")
                         .Register(*registry_);
  repair_failures_ = &prometheus::BuildCounter()
                          .Name("tseasl_repair_failures_total")
                          .Help(
                              "Repairs of t_prev' that failed with an error (not for want of a way round), "
                              "by status code")
                          .Register(*registry_);
  if (!listen.empty()) {
    exposer_ = std::make_unique<prometheus::Exposer>(listen);
    exposer_->RegisterCollectable(registry_);
  }
}

void Metrics::heuristicSearch(const std::string& kind) {
  if (kind != "new" && kind != "kept" && kind != "repaired") return;
  incrementLabelled(*heuristic_searches_, {{"kind", kind}});
}

void Metrics::cycleDone(double latency_ms, const std::string& route) {
  cycles_->Increment();
  latency_->Observe(latency_ms);
  incrementLabelled(*routes_, {{"route", route}});
}

void Metrics::error(const std::string& code) {
  incrementLabelled(*errors_, {{"code", code}});
}

void Metrics::incrementLabelled(prometheus::Family<prometheus::Counter>& family,
                                const prometheus::Labels& labels) {
  std::lock_guard lock(mutex_);
  auto& c = labelled_[{&family, labels}];
  if (c == nullptr) c = &family.Add(labels);
  c->Increment();
}

void Metrics::authRefused(const std::string& code, const std::string& method) {
  incrementLabelled(*auth_refusals_, {{"code", code}, {"method", method}});
}

void Metrics::repairFailed(const std::string& code) {
  incrementLabelled(*repair_failures_, {{"reason", code}});
}

void Metrics::limitRefused(const std::string& limit) {
  incrementLabelled(*limit_refusals_, {{"limit", limit}});
}

std::string Metrics::boundAddress() const {
  if (!exposer_) return {};
  const auto ports = exposer_->GetListeningPorts();
  return ports.empty() ? std::string() : std::to_string(ports.front());
}

}  // namespace tseasl::server
