#include "tseasl/api/plugin_convert.hpp"

#include "tseasl/api/convert.hpp"

#include <cmath>
#include <limits>

namespace tseasl::api {

namespace {
double epsToWire(double eps) {
  return std::isfinite(eps) ? eps : 0.0;
}
double epsFromWire(double eps) {
  return eps > 0.0 ? eps : std::numeric_limits<double>::infinity();
}
}  // namespace

void toMessage(const plugin::PlanResult& plan, v1::SearchStats& out) {
  out.set_found(plan.found);
  out.set_no_path(plan.no_path);
  out.set_stop_reason(toString(plan.stop));
  out.set_final_eps(epsToWire(plan.final_eps));
  out.set_expansions(plan.expansions);
  out.set_first_solution_ms(plan.first_solution_ms);
  out.set_planning_ms(plan.planning_ms);
  out.set_heuristic_ms(plan.heuristic_ms);
  out.set_heuristic_search(plan.heuristic_search);
  out.set_context_bytes(plan.context_bytes);
  for (const auto& s : plan.solutions) {
    auto* m = out.add_solutions();
    m->set_eps(epsToWire(s.eps));
    m->set_cost(s.cost);
    m->set_expansions(s.expansions);
    m->set_time_ms(s.time_ms);
  }
  for (const auto& p : plan.open_nodes) {
    out.add_open_nodes(p.x());
    out.add_open_nodes(p.y());
  }
  for (const auto& p : plan.closed_nodes) {
    out.add_closed_nodes(p.x());
    out.add_closed_nodes(p.y());
  }
}

void toMessage(const plugin::Decision& d, v1::Decision& out) {
  out.set_route(static_cast<v1::Route>(static_cast<int>(d.route)));
  out.set_cost_now(d.cost_now);
  out.set_cost_prev_updated(d.cost_prev_updated);
  out.set_cost_prev_repaired(d.cost_prev_repaired);
  out.set_alpha(d.alpha);
  out.set_distance_to_prev(d.distance_to_prev);
  out.set_prev_collided(d.prev_collided);
  out.set_mhd(d.mhd);
  out.set_mhd_defined(d.mhd_defined);
  out.set_plan_ms(d.plan_ms);
  out.set_update_ms(d.update_ms);
  out.set_repair_ms(d.repair_ms);
  out.set_repair_note(d.repair_note);
  out.set_prev_evaluated(d.prev_evaluated);
  out.set_repair_error_code(d.repair_error_code);
  out.set_repair_error(d.repair_error);
}

plugin::PlanResult planResultFromMessage(const v1::PlanResponse& r) {
  plugin::PlanResult out;
  const auto& s = r.search();
  out.found = s.found();
  out.trajectory = fromMessage(r.trajectory());
  out.cost = r.cost();
  out.no_path = s.no_path();
  out.final_eps = s.found() ? epsFromWire(s.final_eps()) : std::numeric_limits<double>::infinity();
  for (const StopReason reason :
       {StopReason::kDeadline, StopReason::kCancelled, StopReason::kExpansionLimit, StopReason::kYielded}) {
    if (s.stop_reason() == toString(reason)) out.stop = reason;
  }
  out.expansions = s.expansions();
  out.first_solution_ms = s.first_solution_ms();
  out.planning_ms = s.planning_ms();
  out.heuristic_ms = s.heuristic_ms();
  out.heuristic_search = s.heuristic_search();
  out.context_bytes = s.context_bytes();
  for (const auto& sol : s.solutions()) {
    out.solutions.push_back({epsFromWire(sol.eps()), sol.cost(), sol.expansions(), sol.time_ms()});
  }
  for (int i = 0; i + 1 < s.open_nodes_size(); i += 2)
    out.open_nodes.emplace_back(s.open_nodes(i), s.open_nodes(i + 1));
  for (int i = 0; i + 1 < s.closed_nodes_size(); i += 2) {
    out.closed_nodes.emplace_back(s.closed_nodes(i), s.closed_nodes(i + 1));
  }
  return out;
}

}  // namespace tseasl::api
