#include "tseasl/plugin/status.hpp"
#include "tseasl/plugin/arbiter.hpp"

namespace tseasl::plugin {

const char* toString(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "OK";
    case StatusCode::kInvalidArgument: return "INVALID_ARGUMENT";
    case StatusCode::kNotFound: return "NOT_FOUND";
    case StatusCode::kFailedPrecondition: return "FAILED_PRECONDITION";
    case StatusCode::kResourceExhausted: return "RESOURCE_EXHAUSTED";
    case StatusCode::kDeadlineExceeded: return "DEADLINE_EXCEEDED";
    case StatusCode::kCancelled: return "CANCELLED";
    case StatusCode::kUnimplemented: return "UNIMPLEMENTED";
    case StatusCode::kInternal: return "INTERNAL";
  }
  return "UNKNOWN";
}

std::string Status::toString() const {
  std::string s = plugin::toString(code);
  if (!message.empty()) s += ": " + message;
  return s;
}

const char* toString(Route route) {
  switch (route) {
    case Route::kFirstCycle: return "first_cycle";
    case Route::kNewCheaper: return "new_cheaper";
    case Route::kPreviousKept: return "previous_kept";
    case Route::kPreviousRepaired: return "previous_repaired";
    case Route::kNewAfterFailedRepair: return "new_after_failed_repair";
    case Route::kNewBeyondDistance: return "new_beyond_distance";
    case Route::kNoPath: return "no_path";
    case Route::kPreviousRejoined: return "previous_rejoined";
    case Route::kNewUncompared: return "new_uncompared";
  }
  return "unknown";
}

}  // namespace tseasl::plugin
