#include "tseasl/core/ara_star.hpp"

namespace tseasl {

void AraStar::prepare(std::size_t n) {
  if (g_.size() != n) {
    g_.assign(n, 0.0);
    parent_.assign(n, 0);
    seen_.assign(n, 0);
    closed_.assign(n, 0);
    incons_mark_.assign(n, 0);
    search_id_ = 0;
    iteration_ = 0;
  }
  if (search_id_ >= 0x7ffffff0U || iteration_ >= 0xfffffff0U) {
    std::fill(seen_.begin(), seen_.end(), 0);
    std::fill(closed_.begin(), closed_.end(), 0);
    std::fill(incons_mark_.begin(), incons_mark_.end(), 0);
    search_id_ = 0;
    iteration_ = 0;
  }
  ++search_id_;
  ++iteration_;
  heap_.clear();
  incons_.clear();
  expanded_.clear();
}

std::vector<std::uint32_t> AraStar::closedStates() const {
  std::vector<std::uint32_t> out = expanded_;
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<std::uint32_t> AraStar::openStates() const {
  std::vector<std::uint32_t> out;
  for (const auto& e : heap_) {
    if (!stale(e)) out.push_back(e.state);
  }
  out.insert(out.end(), incons_.begin(), incons_.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace tseasl
