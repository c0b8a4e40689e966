#pragma once
// Who is calling, and what they may do.
//
// A caller's identity comes from its verified client certificate (its first URI SAN, else its
// CN) or from a bearer token in the `authorization` metadata ("Bearer <token>"), looked up by
// the token's SHA-256 in `server.auth.tokens_file`. That file maps each identity to a role:
//   robot  may open Navigate under its own robot id only (the identity, or its `robot_id`);
//   tool   may call Plan and ListProfiles;
//   admin  may do everything.
// With no tokens file, authentication is off: every caller is an anonymous admin (today's
// behaviour, for a trusted network or loopback).

#include <grpcpp/grpcpp.h>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace tseasl::server {

enum class Role { kRobot, kTool, kAdmin };
[[nodiscard]] const char* roleName(Role role);

enum class Method { kNavigate, kPlan, kListProfiles };
[[nodiscard]] const char* methodName(Method method);

/// An authenticated caller (or the anonymous admin when authentication is off).
struct Caller {
  std::string identity;  ///< "" when authentication is off
  Role role = Role::kAdmin;
  std::string robot_id;  ///< the robot id a robot-role caller may use
  std::string via;       ///< "certificate", "token" or "none"
  std::string peer;      ///< the transport's peer ("ipv4:10.0.0.7:40312")
};

/// The parsed tokens file: identity -> role, robot id, SHA-256 of its token (optional: an
/// identity that only authenticates by certificate has none).
class IdentityTable {
 public:
  struct Entry {
    std::string identity;
    Role role = Role::kRobot;
    std::string robot_id;
    std::optional<std::array<std::uint8_t, 32>> token_sha256;
  };
  /// Throws tseasl::Error naming the file, the identity and what is wrong.
  static IdentityTable load(const std::string& file);
  static IdentityTable parse(const std::string& yaml_text, const std::string& where);

  /// The entry whose token hashes to SHA-256(token). Every entry is compared, in constant time,
  /// so the time taken says nothing about which hash was close.
  [[nodiscard]] const Entry* byToken(const std::string& token) const;
  [[nodiscard]] const Entry* byIdentity(const std::string& identity) const;
  [[nodiscard]] std::size_t size() const { return entries_.size(); }

 private:
  std::map<std::string, Entry> entries_;
};

[[nodiscard]] std::array<std::uint8_t, 32> sha256(const std::string& bytes);

class Authenticator {
 public:
  /// `tokens_file` empty: authentication off. Throws tseasl::Error when the file is unusable.
  explicit Authenticator(std::string tokens_file);

  [[nodiscard]] bool enabled() const { return !tokens_file_.empty(); }
  /// Re-reads the tokens file (SIGHUP). On an error the old table stays; returns the error ("" ok).
  std::string reload();
  /// The caller of `context`, or UNAUTHENTICATED saying what was missing or wrong.
  grpc::Status authenticate(const grpc::ServerContextBase& context, Caller& caller) const;

 private:
  std::string tokens_file_;
  mutable std::mutex mutex_;
  std::shared_ptr<const IdentityTable> table_;
};

/// OK when `caller` may call `method` (for Navigate, under `robot_id`); PERMISSION_DENIED
/// saying why not otherwise.
[[nodiscard]] grpc::Status authorize(const Caller& caller, Method method, const std::string& robot_id = {});

}  // namespace tseasl::server
