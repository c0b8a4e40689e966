// The server's identity table, its authorization rules and its per-identity limiter.
#include "auth.hpp"
#include "limits.hpp"
#include "server_options.hpp"

#include "tseasl/core/error.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace tseasl::server {
namespace {

std::string hex(const std::array<std::uint8_t, 32>& digest) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (const auto b : digest) {
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}

TEST(IdentityTable, FindsAnIdentityByItsTokensHashAndNoOtherToken) {
  // sha256("abc") is the FIPS 180-2 example value.
  EXPECT_EQ(hex(sha256("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const auto table = IdentityTable::parse(
      "identities:\n"
      "  warthog-1: {role: robot, token_sha256: " +
          hex(sha256("robot-secret")) +
          "}\n"
          "  ui: {role: tool, token_sha256: " +
          hex(sha256("tool-secret")) +
          "}\n"
          "  spiffe://fleet/robot/w2: {role: robot, robot_id: w2}\n",
      "test");
  ASSERT_EQ(table.size(), 3U);
  ASSERT_NE(table.byToken("robot-secret"), nullptr);
  EXPECT_EQ(table.byToken("robot-secret")->identity, "warthog-1");
  EXPECT_EQ(table.byToken("robot-secret")->robot_id, "warthog-1") << "a robot's id defaults to its identity";
  EXPECT_EQ(table.byToken("tool-secret")->role, Role::kTool);
  EXPECT_EQ(table.byToken("robot-secre"), nullptr);
  EXPECT_EQ(table.byToken(""), nullptr) << "an identity without a token is not found by an empty one";
  ASSERT_NE(table.byIdentity("spiffe://fleet/robot/w2"), nullptr);
  EXPECT_EQ(table.byIdentity("spiffe://fleet/robot/w2")->robot_id, "w2");
}

TEST(IdentityTable, NamesWhatIsWrongInABrokenFile) {
  const auto error = [](const std::string& text) {
    try {
      (void)IdentityTable::parse(text, "ids.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("robots: {}").find("identities"), std::string::npos);
  EXPECT_NE(error("identities:\n  a: {role: pilot}").find("identities.a.role"), std::string::npos);
  EXPECT_NE(error("identities:\n  a: {role: tool, token_sha256: abc}").find("64 hex digits"),
            std::string::npos);
  EXPECT_NE(error("identities:\n  a: {role: tool, colour: red}").find("identities.a.colour"),
            std::string::npos);
  EXPECT_NE(error("identities: [").find("ids.yaml"), std::string::npos);
  EXPECT_THROW((void)IdentityTable::load("/nonexistent/ids.yaml"), Error);
}

TEST(Authorize, RobotsNavigateAsThemselvesToolsPlanAdminsDoAll) {
  Caller robot{"spiffe://fleet/robot/w2", Role::kRobot, "w2", "certificate", "ipv4:10.0.0.2:1"};
  Caller tool{"ui", Role::kTool, "ui", "token", "ipv4:10.0.0.3:1"};
  Caller admin{"ops", Role::kAdmin, "ops", "token", "ipv4:10.0.0.4:1"};
  EXPECT_TRUE(authorize(robot, Method::kNavigate, "w2").ok());
  const auto other = authorize(robot, Method::kNavigate, "w3");
  EXPECT_EQ(other.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(other.error_message().find("only as robot 'w2'"), std::string::npos) << other.error_message();
  EXPECT_EQ(authorize(robot, Method::kPlan).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(authorize(robot, Method::kListProfiles).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(authorize(tool, Method::kPlan).ok());
  EXPECT_TRUE(authorize(tool, Method::kListProfiles).ok());
  EXPECT_EQ(authorize(tool, Method::kNavigate, "ui").error_code(), grpc::StatusCode::PERMISSION_DENIED);
  for (const auto m : {Method::kNavigate, Method::kPlan, Method::kListProfiles})
    EXPECT_TRUE(authorize(admin, m, "anything").ok());
}

TEST(IdentityLimiter, RefusesMessagesBeyondTheRateAndRefillsOverTime) {
  LimitOptions o;
  o.messages_per_s = 10.0;  // a bucket of 20
  o.bytes_per_s = 0.0;
  IdentityLimiter limiter(o, 1024);
  int admitted = 0;
  for (int k = 0; k < 100; ++k) admitted += limiter.admit("a", 10).refused() ? 0 : 1;
  EXPECT_GE(admitted, 20);
  EXPECT_LE(admitted, 22);
  const auto refusal = limiter.admit("a", 10);
  EXPECT_EQ(refusal.limit, "messages_per_s");
  EXPECT_FALSE(limiter.admit("b", 10).refused()) << "another identity has its own bucket";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(limiter.admit("a", 10).refused()) << "the bucket refills at the rate";
}

TEST(IdentityLimiter, RefusesBytesBeyondTheRateButAlwaysLetsOneLargestMessageThrough) {
  LimitOptions o;
  o.messages_per_s = 0.0;
  o.bytes_per_s = 1000.0;
  IdentityLimiter limiter(o, 5000);
  EXPECT_FALSE(limiter.admit("a", 5000).refused()) << "a full bucket holds one largest message";
  const auto refusal = limiter.admit("a", 500);
  EXPECT_EQ(refusal.limit, "bytes_per_s");
  EXPECT_NE(refusal.message.find("server.limits.bytes_per_s"), std::string::npos);
}

TEST(IdentityLimiter, CountsOpenStreamsPerIdentity) {
  LimitOptions o;
  o.streams = 2;
  IdentityLimiter limiter(o, 1024);
  EXPECT_FALSE(limiter.openStream("a").refused());
  EXPECT_FALSE(limiter.openStream("a").refused());
  EXPECT_EQ(limiter.openStream("a").limit, "streams");
  EXPECT_FALSE(limiter.openStream("b").refused());
  limiter.closeStream("a");
  EXPECT_FALSE(limiter.openStream("a").refused());
}

TEST(IdentityLimiter, KeepsAtMostItsBoundOfIdentitiesWithoutOpenStreams) {
  LimitOptions o;
  IdentityLimiter limiter(o, 1024, 64);
  for (int k = 0; k < 10000; ++k) (void)limiter.admit("peer-" + std::to_string(k), 100);
  EXPECT_LE(limiter.tracked(), 64U);
  // An identity with an open stream is never dropped, so its stream count stays right.
  o.streams = 1;
  IdentityLimiter streams(o, 1024, 4);
  ASSERT_FALSE(streams.openStream("robot").refused());
  for (int k = 0; k < 100; ++k) (void)streams.admit("peer-" + std::to_string(k), 100);
  EXPECT_EQ(streams.openStream("robot").limit, "streams");
}

TEST(ServerOptions, TlsAuthAndLimitsAreParsedAndCheckedNamingTheKey) {
  std::vector<std::string> errors;
  auto o = parseServerOptions(YAML::Load("tls: {cert_file: s.pem, key_file: s.key, client_ca_file: ca.pem, "
                                         "client_auth: require}\nauth: {tokens_file: ids.yaml}\n"
                                         "limits: {messages_per_s: 50, streams: 2}\nallow_insecure: true"),
                              errors);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(o.tls.client_auth, "require");
  EXPECT_EQ(o.tokens_file, "ids.yaml");
  EXPECT_EQ(o.limits.streams, 2);
  EXPECT_DOUBLE_EQ(o.limits.messages_per_s, 50.0);
  EXPECT_TRUE(o.allow_insecure);
  const auto errorsOf = [](const std::string& yaml) {
    std::vector<std::string> e;
    (void)parseServerOptions(YAML::Load(yaml), e);
    std::string all;
    for (const auto& x : e) all += x + "\n";
    return all;
  };
  EXPECT_NE(errorsOf("tls: {cert_file: s.pem}").find("server.tls: cert_file and key_file go together"),
            std::string::npos);
  EXPECT_NE(
      errorsOf("tls: {cert_file: s.pem, key_file: k, client_auth: require}").find("needs client_ca_file"),
      std::string::npos);
  EXPECT_NE(
      errorsOf("tls: {cert_file: s.pem, key_file: k, client_auth: maybe}").find("server.tls.client_auth"),
      std::string::npos);
  EXPECT_NE(errorsOf("auth: {token_file: x}").find("server.auth.token_file: unknown key"), std::string::npos);
  EXPECT_NE(errorsOf("limits: {streams: -1}").find("server.limits.streams"), std::string::npos);
  EXPECT_NE(errorsOf("allow_insecure: perhaps").find("server.allow_insecure"), std::string::npos);
}

TEST(ServerOptions, LoopbackAddressesAreRecognised) {
  for (const char* a :
       {"127.0.0.1:50051", "localhost:1", "[::1]:50051", "127.1.2.3:0", "unix:/run/tseasl.sock"})
    EXPECT_TRUE(isLoopbackAddress(a)) << a;
  for (const char* a : {"0.0.0.0:50051", "[::]:50051", "10.0.0.7:50051", "planner.example:443"})
    EXPECT_FALSE(isLoopbackAddress(a)) << a;
}

}  // namespace
}  // namespace tseasl::server
