#include "tseasl/core/ara_star.hpp"

namespace tseasl {

void AraStar::prepare(std::size_t n) {
  // Zero pages, not written ones: a search pays for the states it touches, not for the map.
  if (nodes_.size() != n) {
    nodes_.resize(n);
    search_id_ = 0;
    iteration_ = 0;
  } else if (search_id_ >= 0x7ffffff0U || iteration_ >= 0xfffffff0U ||
             nodes_.residentBytes() > kKeptRecordBytes) {
    nodes_.clear();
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
