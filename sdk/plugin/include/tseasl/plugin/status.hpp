#pragma once
// Status values: the only way errors cross the plugin boundary. Plugin entry points catch every
// exception (see guard()) and return a Status with a message naming what is wrong.

#include <exception>
#include <string>
#include <utility>

namespace tseasl::plugin {

/// Mirrors the gRPC codes the server maps them to (server/ has the one mapping function).
enum class StatusCode : int {
  kOk = 0,
  kInvalidArgument = 1,     ///< malformed input: a map, a pose off the map, a bad parameter
  kNotFound = 2,            ///< an unknown id
  kFailedPrecondition = 3,  ///< called in the wrong state (not configured, no map yet)
  kResourceExhausted = 4,   ///< over a limit
  kDeadlineExceeded = 5,    ///< the stop condition's deadline passed before any result
  kCancelled = 6,           ///< the stop condition's cancel flag was raised
  kUnimplemented = 7,       ///< the plugin does not offer this operation
  kInternal = 8,            ///< a bug or an unexpected exception inside the plugin
};

[[nodiscard]] const char* toString(StatusCode code);

struct [[nodiscard]] Status {
  StatusCode code = StatusCode::kOk;
  std::string message;

  Status() = default;
  Status(StatusCode c, std::string m) : code(c), message(std::move(m)) {}
  static Status success() { return {}; }
  [[nodiscard]] bool ok() const { return code == StatusCode::kOk; }
  explicit operator bool() const { return ok(); }
  /// "INVALID_ARGUMENT: message".
  [[nodiscard]] std::string toString() const;
};

inline Status invalidArgument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status failedPrecondition(std::string m) {
  return {StatusCode::kFailedPrecondition, std::move(m)};
}
inline Status notFound(std::string m) {
  return {StatusCode::kNotFound, std::move(m)};
}
inline Status internalError(std::string m) {
  return {StatusCode::kInternal, std::move(m)};
}

/// Runs f (which returns a Status) and turns any exception into a Status: tseasl::Error (bad
/// input detected by the SDK's core) becomes INVALID_ARGUMENT, anything else INTERNAL. Every
/// plugin entry point wraps its body in it so that no exception crosses the boundary.
template <class F>
Status guard(const char* operation, F&& f) noexcept;

}  // namespace tseasl::plugin

#include "tseasl/core/error.hpp"

namespace tseasl::plugin {
template <class F>
Status guard(const char* operation, F&& f) noexcept {
  try {
    return std::forward<F>(f)();
  } catch (const tseasl::Error& e) {
    return {StatusCode::kInvalidArgument, std::string(operation) + ": " + e.what()};
  } catch (const std::bad_alloc&) {
    return {StatusCode::kResourceExhausted, std::string(operation) + ": out of memory"};
  } catch (const std::exception& e) {
    return {StatusCode::kInternal, std::string(operation) + ": " + e.what()};
  } catch (...) {
    return {StatusCode::kInternal, std::string(operation) + ": unknown exception"};
  }
}
}  // namespace tseasl::plugin
