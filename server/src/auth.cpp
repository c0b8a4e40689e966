#include "auth.hpp"

#include "tseasl/core/error.hpp"

#include <grpc/grpc_security_constants.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

namespace tseasl::server {

const char* roleName(Role role) {
  switch (role) {
    case Role::kRobot: return "robot";
    case Role::kTool: return "tool";
    case Role::kAdmin: return "admin";
  }
  return "?";
}

const char* methodName(Method method) {
  switch (method) {
    case Method::kNavigate: return "Navigate";
    case Method::kPlan: return "Plan";
    case Method::kListProfiles: return "ListProfiles";
  }
  return "?";
}

std::array<std::uint8_t, 32> sha256(const std::string& bytes) {
  std::array<std::uint8_t, 32> out{};
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), out.data(), &size, EVP_sha256(), nullptr) != 1 || size != 32) {
    throw Error("SHA-256 failed (OpenSSL)");
  }
  return out;
}

namespace {

std::optional<std::array<std::uint8_t, 32>> parseHex32(const std::string& hex) {
  if (hex.size() != 64) return std::nullopt;
  std::array<std::uint8_t, 32> out{};
  const auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t k = 0; k < 32; ++k) {
    const int hi = nibble(hex[2 * k]);
    const int lo = nibble(hex[2 * k + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out[k] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return out;
}

std::optional<Role> parseRole(const std::string& name) {
  if (name == "robot") return Role::kRobot;
  if (name == "tool") return Role::kTool;
  if (name == "admin") return Role::kAdmin;
  return std::nullopt;
}

/// The first value of an auth-context property, or "".
std::string property(const grpc::AuthContext& auth, const char* name) {
  const auto values = auth.FindPropertyValues(name);
  return values.empty() ? std::string() : std::string(values.front().data(), values.front().size());
}

}  // namespace

IdentityTable IdentityTable::load(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot read the tokens file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), file);
}

IdentityTable IdentityTable::parse(const std::string& yaml_text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw Error(where + ": " + e.what());
  }
  const YAML::Node identities = root.IsMap() ? root["identities"] : YAML::Node();
  if (!identities || !identities.IsMap()) {
    throw Error(where + ": must hold 'identities:', a mapping of identity -> {role, token_sha256, robot_id}");
  }
  IdentityTable table;
  for (const auto& kv : identities) {
    if (!kv.first.IsScalar() || kv.first.Scalar().empty())
      throw Error(where + ": an identity must be a string");
    Entry e;
    e.identity = kv.first.Scalar();
    const std::string at = where + ": identities." + e.identity;
    const YAML::Node& v = kv.second;
    if (!v.IsMap()) throw Error(at + ": must be a mapping {role, token_sha256, robot_id}");
    for (const auto& field : v) {
      const std::string key = field.first.IsScalar() ? field.first.Scalar() : std::string("?");
      if (key != "role" && key != "token_sha256" && key != "robot_id") {
        throw Error(at + "." + key + ": unknown key (known: role, token_sha256, robot_id)");
      }
      if (!field.second.IsScalar()) throw Error(at + "." + key + ": must be a string");
    }
    const auto role = v["role"] ? parseRole(v["role"].Scalar()) : std::nullopt;
    if (!role) throw Error(at + ".role: must be one of robot, tool, admin");
    e.role = *role;
    e.robot_id = v["robot_id"] ? v["robot_id"].Scalar() : e.identity;
    if (v["token_sha256"]) {
      e.token_sha256 = parseHex32(v["token_sha256"].Scalar());
      if (!e.token_sha256) {
        throw Error(at + ".token_sha256: must be 64 hex digits (printf %s TOKEN | sha256sum)");
      }
    }
    table.entries_.emplace(e.identity, std::move(e));
  }
  return table;
}

const IdentityTable::Entry* IdentityTable::byToken(const std::string& token) const {
  const auto digest = sha256(token);
  const Entry* found = nullptr;
  for (const auto& [identity, e] : entries_) {
    if (!e.token_sha256) continue;
    // No early exit: every hash is compared.
    const bool same = CRYPTO_memcmp(digest.data(), e.token_sha256->data(), digest.size()) == 0;
    if (same && found == nullptr) found = &e;
  }
  return found;
}

const IdentityTable::Entry* IdentityTable::byIdentity(const std::string& identity) const {
  const auto it = entries_.find(identity);
  return it == entries_.end() ? nullptr : &it->second;
}

Authenticator::Authenticator(std::string tokens_file) : tokens_file_(std::move(tokens_file)) {
  if (enabled()) table_ = std::make_shared<const IdentityTable>(IdentityTable::load(tokens_file_));
}

std::string Authenticator::reload() {
  if (!enabled()) return {};
  try {
    auto table = std::make_shared<const IdentityTable>(IdentityTable::load(tokens_file_));
    std::lock_guard lock(mutex_);
    table_ = std::move(table);
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

grpc::Status Authenticator::authenticate(const grpc::ServerContextBase& context, Caller& caller) const {
  caller = Caller{};
  caller.peer = context.peer();
  if (!enabled()) {
    caller.via = "none";
    return grpc::Status::OK;
  }
  std::shared_ptr<const IdentityTable> table;
  {
    std::lock_guard lock(mutex_);
    table = table_;
  }
  const auto unauthenticated = [](const std::string& why) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, why);
  };
  // A verified client certificate: gRPC sets these properties only after verifying the chain.
  std::string cert_identity;
  if (const auto auth = context.auth_context(); auth && auth->IsPeerAuthenticated()) {
    cert_identity = property(*auth, GRPC_PEER_URI_PROPERTY_NAME);
    if (cert_identity.empty()) cert_identity = property(*auth, GRPC_X509_CN_PROPERTY_NAME);
  }
  const IdentityTable::Entry* by_token = nullptr;
  const auto& metadata = context.client_metadata();
  const auto header = metadata.find("authorization");
  if (header != metadata.end()) {
    const std::string value(header->second.data(), header->second.size());
    constexpr std::string_view kBearer = "Bearer ";
    if (value.rfind(kBearer, 0) != 0) {
      return unauthenticated("the authorization metadata must be 'Bearer <token>'");
    }
    by_token = table->byToken(value.substr(kBearer.size()));
    if (by_token == nullptr) return unauthenticated("the bearer token is not in the server's tokens file");
  }
  const IdentityTable::Entry* entry = by_token;
  caller.via = by_token != nullptr ? "token" : "none";
  if (!cert_identity.empty()) {
    const IdentityTable::Entry* by_cert = table->byIdentity(cert_identity);
    if (by_cert == nullptr) {
      return unauthenticated("the client certificate's identity '" + cert_identity +
                             "' is not in the server's tokens file");
    }
    if (by_token != nullptr && by_token != by_cert) {
      return unauthenticated("the client certificate says '" + cert_identity +
                             "' but the token belongs to '" + by_token->identity + "'");
    }
    entry = by_cert;
    caller.via = "certificate";
  }
  if (entry == nullptr) {
    return unauthenticated("no credentials: send a client certificate or 'authorization: Bearer <token>'");
  }
  caller.identity = entry->identity;
  caller.role = entry->role;
  caller.robot_id = entry->robot_id;
  return grpc::Status::OK;
}

grpc::Status authorize(const Caller& caller, Method method, const std::string& robot_id) {
  if (caller.role == Role::kAdmin) return grpc::Status::OK;
  const auto denied = [&](const std::string& why) {
    return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                        "identity '" + caller.identity + "' (role " + roleName(caller.role) + ") " + why);
  };
  switch (method) {
    case Method::kNavigate:
      if (caller.role != Role::kRobot) return denied("may not open Navigate streams (robot or admin role)");
      if (robot_id != caller.robot_id) {
        return denied("may navigate only as robot '" + caller.robot_id + "', not '" + robot_id + "'");
      }
      return grpc::Status::OK;
    case Method::kPlan:
    case Method::kListProfiles:
      if (caller.role != Role::kTool) {
        return denied(std::string("may not call ") + methodName(method) + " (tool or admin role)");
      }
      return grpc::Status::OK;
  }
  return denied("unknown method");
}

}  // namespace tseasl::server
