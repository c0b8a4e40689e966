// TLS, identities, authorization and per-identity limits against a real server: certificates
// made with scripts/make-pki.sh (openssl), clients through the SDK's channel options.
#include "attacks.hpp"
#include "integration_support.hpp"
#include "net.hpp"

#include "tseasl/api/convert.hpp"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>

namespace tseasl::test {
namespace {

using namespace std::chrono_literals;

/// One PKI for the suite: CA "ca", a second CA "other" (an impostor's), clients, tokens.
class Secure : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(scratchDir("secure"));
    const std::string script = std::string(TSEASL_SOURCE_DIR) + "/scripts/make-pki.sh";
    const auto run = [](const std::string& cmd) {
      ASSERT_EQ(std::system((cmd + " >/dev/null").c_str()), 0) << cmd;
    };
    run(script + " " + (*dir_ / "pki").string() +
        " --client warthog-1=spiffe://fleet.test/robot/warthog-1 --client planner-tool --client stranger");
    run(script + " " + (*dir_ / "other").string() +
        " --client warthog-1=spiffe://fleet.test/robot/warthog-1");
    for (const auto& [name, token] : std::map<std::string, std::string>{
             {"tool", "tool-token-5f1c"}, {"robot3", "robot-token-77aa"}, {"admin", "admin-token-9e02"}}) {
      std::ofstream(*dir_ / (name + ".token")) << token << "\n";
    }
    writeIdentities(false);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::filesystem::path path(const std::string& name) { return *dir_ / name; }
  static void writeIdentities(bool with_late_tool) {
    std::ofstream out(*dir_ / "identities.yaml");
    out << "identities:\n"
        << "  planner-tool: {role: tool, token_sha256: " << sha256Hex("tool-token-5f1c") << "}\n"
        << "  warthog-3: {role: robot, token_sha256: " << sha256Hex("robot-token-77aa") << "}\n"
        << "  ops: {role: admin, token_sha256: " << sha256Hex("admin-token-9e02") << "}\n"
        << "  spiffe://fleet.test/robot/warthog-1: {role: robot, robot_id: warthog-1}\n";
    if (with_late_tool)
      out << "  late-tool: {role: tool, token_sha256: " << sha256Hex("late-token-31") << "}\n";
  }
  /// A configuration in the suite's folder (its files are relative to it).
  static std::filesystem::path config(const std::string& name, const std::string& server_section) {
    const auto file = *dir_ / name;
    std::ofstream(file) << "server:\n"
                        << server_section << "robots:\n  warthog: {}\n"
                        << "search_spaces:\n  keasl: {plugin: keasl}\n"
                        << "arbiters:\n  tseasl: {plugin: tseasl_alpha, alpha: 0.95}\n"
                        << "profiles:\n  default: {search_space: keasl, arbiter: tseasl, robot: warthog}\n";
    return file;
  }
  static client::ChannelOptions trusting(const std::string& ca = "pki/ca.pem") {
    client::ChannelOptions o;
    o.ca_file = path(ca).string();
    return o;
  }
  static client::ChannelOptions withToken(const std::string& token_name) {
    auto o = trusting();
    o.token_file = path(token_name + ".token").string();
    return o;
  }
  static client::ChannelOptions withCertificate(const std::string& pki, const std::string& name) {
    auto o = trusting();
    o.cert_file = path(pki + "/" + name + ".pem").string();
    o.key_file = path(pki + "/" + name + ".key").string();
    return o;
  }
  static grpc::StatusCode listProfiles(const std::string& address, const client::ChannelOptions& o,
                                       std::string* message = nullptr) {
    client::Client c(address, o);
    v1::ListProfilesResponse response;
    const auto st = c.listProfiles(response, 5s);
    if (message) *message = st.message;
    return st.code;
  }
  static grpc::StatusCode navigate(const std::string& address, const client::ChannelOptions& o,
                                   const std::string& robot_id, std::unique_ptr<client::Session>& session,
                                   std::string* message = nullptr) {
    client::Client c(address, o);
    const auto st = c.tryNavigate(robot_id, "default", session, {}, 5s);
    if (message) *message = st.message;
    return st.code;
  }
  static inline std::filesystem::path* dir_ = nullptr;
  static constexpr const char* kTls =
      "  tls: {cert_file: pki/server.pem, key_file: pki/server.key, client_ca_file: pki/ca.pem, "
      "client_auth: request, reload_interval_s: 1}\n";
};

TEST_F(Secure, ATlsServerTalksTlsOnlyAndChecksItsCertificateAgainstTheClientsCa) {
  ServerProcess server(config("tls.yaml", kTls));
  ASSERT_TRUE(server.running()) << server.startError();
  EXPECT_EQ(listProfiles(server.address(), {}), grpc::StatusCode::UNAVAILABLE) << "plaintext to a TLS port";
  EXPECT_EQ(listProfiles(server.address(), trusting()), grpc::StatusCode::OK);
  EXPECT_EQ(listProfiles(server.address(), trusting("other/ca.pem")), grpc::StatusCode::UNAVAILABLE)
      << "a client trusting another CA does not accept the server";
  auto wrong_name = trusting();
  wrong_name.server_name = "planner.elsewhere.example";
  EXPECT_EQ(listProfiles(server.address(), wrong_name), grpc::StatusCode::UNAVAILABLE)
      << "the server's certificate does not name that host";
}

TEST_F(Secure, RequiredClientCertificatesMustComeFromTheConfiguredCa) {
  ServerProcess server(config("mtls.yaml",
                              "  tls: {cert_file: pki/server.pem, key_file: pki/server.key, "
                              "client_ca_file: pki/ca.pem, client_auth: require}\n"));
  ASSERT_TRUE(server.running()) << server.startError();
  EXPECT_EQ(listProfiles(server.address(), trusting()), grpc::StatusCode::UNAVAILABLE) << "no certificate";
  EXPECT_EQ(listProfiles(server.address(), withCertificate("other", "warthog-1")),
            grpc::StatusCode::UNAVAILABLE)
      << "an impostor's certificate from another CA, with the same names";
  EXPECT_EQ(listProfiles(server.address(), withCertificate("pki", "planner-tool")), grpc::StatusCode::OK)
      << "no tokens file: authentication is off, a verified client is enough";
}

TEST_F(Secure, IdentitiesComeFromCertificatesOrTokensAndRolesDecideWhatTheyMayDo) {
  const int metrics_port = freePort();
  ServerProcess server(config("auth.yaml", std::string(kTls) + "  auth: {tokens_file: identities.yaml}\n"),
                       {"--metrics-listen", "127.0.0.1:" + std::to_string(metrics_port)});
  ASSERT_TRUE(server.running()) << server.startError();
  const std::string a = server.address();
  std::string why;
  EXPECT_EQ(listProfiles(a, trusting(), &why), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(why.find("no credentials"), std::string::npos) << why;
  std::ofstream(path("bogus.token")) << "not-a-token";
  EXPECT_EQ(listProfiles(a, withToken("bogus"), &why), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(why.find("not in the server's tokens file"), std::string::npos) << why;
  EXPECT_EQ(listProfiles(a, withCertificate("pki", "stranger"), &why), grpc::StatusCode::UNAUTHENTICATED)
      << "a valid certificate whose identity the tokens file does not list";
  EXPECT_NE(why.find("'stranger'"), std::string::npos) << why;

  // tool: Plan and ListProfiles, not Navigate.
  EXPECT_EQ(listProfiles(a, withToken("tool")), grpc::StatusCode::OK);
  std::unique_ptr<client::Session> session;
  EXPECT_EQ(navigate(a, withToken("tool"), "planner-tool", session, &why),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(why.find("may not open Navigate"), std::string::npos) << why;
  // robot by certificate (its URI SAN): its own id only, and nothing else.
  EXPECT_EQ(navigate(a, withCertificate("pki", "warthog-1"), "warthog-1", session), grpc::StatusCode::OK);
  session.reset();
  EXPECT_EQ(navigate(a, withCertificate("pki", "warthog-1"), "warthog-3", session, &why),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(why.find("only as robot 'warthog-1'"), std::string::npos) << why;
  EXPECT_EQ(listProfiles(a, withCertificate("pki", "warthog-1")), grpc::StatusCode::PERMISSION_DENIED);
  // robot by token: planning works end to end.
  ASSERT_EQ(navigate(a, withToken("robot3"), "warthog-3", session), grpc::StatusCode::OK);
  sendWorld(*session, smallForest(3), smallForestStart(), smallForestGoal());
  const auto outcome = session->cycle({}, 30s);
  ASSERT_TRUE(outcome.ok()) << outcome.status.toString();
  EXPECT_TRUE(outcome.result.has_decision());
  // A certificate and a token that disagree are refused.
  auto both = withCertificate("pki", "warthog-1");
  both.token_file = path("tool.token").string();
  std::unique_ptr<client::Session> mixed;
  EXPECT_EQ(navigate(a, both, "warthog-1", mixed, &why), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(why.find("but the token belongs to 'planner-tool'"), std::string::npos) << why;

  // Counted and audited.
  const std::string page = fetchMetrics(metrics_port);
  EXPECT_NE(page.find("tseasl_auth_refusals_total{code=\"UNAUTHENTICATED\",method=\"ListProfiles\"} 3"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("tseasl_auth_refusals_total{code=\"PERMISSION_DENIED\",method=\"Navigate\"} 2"),
            std::string::npos)
      << page;
  const std::string log = server.log();
  EXPECT_NE(log.find("audit identity=warthog-3 via=token"), std::string::npos) << log;
  EXPECT_NE(log.find("method=Navigate robot_id=warthog-3 outcome=OK"), std::string::npos) << log;
  EXPECT_NE(log.find("audit identity=spiffe://fleet.test/robot/warthog-1 via=certificate"),
            std::string::npos);
  EXPECT_NE(log.find("outcome=PERMISSION_DENIED"), std::string::npos);
}

TEST_F(Secure, OnlyTheSameIdentityMayReplaceARobotsSession) {
  ServerProcess server(
      config("takeover.yaml", std::string(kTls) + "  auth: {tokens_file: identities.yaml}\n"));
  ASSERT_TRUE(server.running()) << server.startError();
  std::unique_ptr<client::Session> robot;
  ASSERT_EQ(navigate(server.address(), withToken("robot3"), "warthog-3", robot), grpc::StatusCode::OK);
  // Even an admin may not take a robot's guidance away from it.
  std::unique_ptr<client::Session> thief;
  std::string why;
  EXPECT_EQ(navigate(server.address(), withToken("admin"), "warthog-3", thief, &why),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(why.find("another identity"), std::string::npos) << why;
  EXPECT_FALSE(robot->ended().has_value()) << "the robot's stream goes on";
  // The robot itself reconnecting (a new stream, same identity) replaces its old stream.
  std::unique_ptr<client::Session> again;
  ASSERT_EQ(navigate(server.address(), withToken("robot3"), "warthog-3", again), grpc::StatusCode::OK);
  EXPECT_TRUE(again->helloAck().replaced_previous());
  const auto ended = robot->waitEnded(5s);
  ASSERT_TRUE(ended.has_value());
  EXPECT_EQ(ended->code, grpc::StatusCode::ABORTED);
}

TEST_F(Secure, SighupReloadsTheTokensFileAndABrokenOneKeepsTheOldIdentities) {
  ServerProcess server(config("reload.yaml", std::string(kTls) + "  auth: {tokens_file: identities.yaml}\n"));
  ASSERT_TRUE(server.running()) << server.startError();
  std::ofstream(path("late.token")) << "late-token-31";
  EXPECT_EQ(listProfiles(server.address(), withToken("late")), grpc::StatusCode::UNAUTHENTICATED);
  writeIdentities(true);
  ASSERT_EQ(::kill(server.pid(), SIGHUP), 0);
  auto until = std::chrono::steady_clock::now() + 10s;
  grpc::StatusCode code = grpc::StatusCode::UNKNOWN;
  while (std::chrono::steady_clock::now() < until &&
         (code = listProfiles(server.address(), withToken("late"))) != grpc::StatusCode::OK) {
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(code, grpc::StatusCode::OK) << server.log();
  // A broken file: the server says so and keeps what it had.
  std::ofstream(path("identities.yaml")) << "identities: [";
  ASSERT_EQ(::kill(server.pid(), SIGHUP), 0);
  until = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < until &&
         server.log().find("kept the previous") == std::string::npos) {
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_NE(server.log().find("reload: kept the previous identities"), std::string::npos) << server.log();
  EXPECT_EQ(listProfiles(server.address(), withToken("late")), grpc::StatusCode::OK);
  writeIdentities(false);
}

TEST_F(Secure, ServerCertificatesRotateWithoutARestart) {
  // Its own copy of the server's files, rotated to the other CA's server certificate.
  std::filesystem::create_directories(path("rotating"));
  for (const char* f : {"server.pem", "server.key", "ca.pem"})
    std::filesystem::copy_file(path(std::string("pki/") + f), path(std::string("rotating/") + f),
                               std::filesystem::copy_options::overwrite_existing);
  ServerProcess server(config("rotate.yaml",
                              "  tls: {cert_file: rotating/server.pem, key_file: rotating/server.key, "
                              "reload_interval_s: 1}\n"));
  ASSERT_TRUE(server.running()) << server.startError();
  ASSERT_EQ(listProfiles(server.address(), trusting()), grpc::StatusCode::OK);
  EXPECT_EQ(listProfiles(server.address(), trusting("other/ca.pem")), grpc::StatusCode::UNAVAILABLE);
  // Key first, then certificate, each replaced by a rename as a deployment tool would.
  for (const char* f : {"server.key", "server.pem"}) {
    std::filesystem::copy_file(path(std::string("other/") + f), path(std::string("rotating/") + f + ".new"));
    std::filesystem::rename(path(std::string("rotating/") + f + ".new"), path(std::string("rotating/") + f));
  }
  const auto until = std::chrono::steady_clock::now() + 15s;
  grpc::StatusCode code = grpc::StatusCode::UNKNOWN;
  while (std::chrono::steady_clock::now() < until &&
         (code = listProfiles(server.address(), trusting("other/ca.pem"))) != grpc::StatusCode::OK) {
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_EQ(code, grpc::StatusCode::OK) << "new connections get the new certificate\n" << server.log();
  EXPECT_EQ(listProfiles(server.address(), trusting()), grpc::StatusCode::UNAVAILABLE);
}

TEST_F(Secure, PlaintextOnANonLoopbackAddressNeedsAllowInsecure) {
  ServerProcess refused(config("open.yaml", "  log_level: info\n"), {"--listen", "0.0.0.0:0"});
  EXPECT_FALSE(refused.running());
  EXPECT_NE(refused.startError().find("is not a loopback address"), std::string::npos)
      << refused.startError();
  ServerProcess allowed(config("insecure.yaml", "  allow_insecure: true\n"), {"--listen", "0.0.0.0:0"});
  ASSERT_TRUE(allowed.running()) << allowed.startError();
  EXPECT_NE(allowed.log().find("serving PLAINTEXT"), std::string::npos) << allowed.log();
  ServerProcess tls(config("tls-open.yaml", kTls), {"--listen", "0.0.0.0:0"});
  EXPECT_TRUE(tls.running()) << tls.startError();
}

TEST_F(Secure, BrokenTlsFilesAreNamedAtStart) {
  std::ofstream(path("garbage.pem")) << "not a certificate\n";
  ServerProcess garbage(
      config("garbage.yaml", "  tls: {cert_file: garbage.pem, key_file: pki/server.key}\n"));
  EXPECT_FALSE(garbage.running());
  EXPECT_NE(garbage.startError().find("holds no PEM certificate"), std::string::npos) << garbage.startError();
  ServerProcess mismatch(
      config("mismatch.yaml", "  tls: {cert_file: pki/server.pem, key_file: other/server.key}\n"));
  EXPECT_FALSE(mismatch.running());
  EXPECT_NE(mismatch.startError().find("does not belong to the certificate"), std::string::npos);
  ServerProcess missing(config("missing.yaml", "  auth: {tokens_file: nowhere.yaml}\n"));
  EXPECT_FALSE(missing.running());
  EXPECT_NE(missing.startError().find("nowhere.yaml"), std::string::npos) << missing.startError();
}

TEST_F(Secure, PerIdentityLimitsAnswerResourceExhausted) {
  const int metrics_port = freePort();
  ServerProcess server(
      config("limits.yaml", std::string(kTls) + "  auth: {tokens_file: identities.yaml}\n"
                                                "  limits: {messages_per_s: 5, streams: 1}\n"),
      {"--metrics-listen", "127.0.0.1:" + std::to_string(metrics_port)});
  ASSERT_TRUE(server.running()) << server.startError();
  // Streams: one per identity. (A robot's second stream under its own id replaces the first, so an
  // admin driving two robots shows the limit.)
  std::unique_ptr<client::Session> first;
  std::unique_ptr<client::Session> second;
  ASSERT_EQ(navigate(server.address(), withToken("admin"), "rover-a", first), grpc::StatusCode::OK);
  std::string why;
  EXPECT_EQ(navigate(server.address(), withToken("admin"), "rover-b", second, &why),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(why.find("server.limits.streams"), std::string::npos) << why;
  // Messages: a bucket of 10, refilled at 5 per second; a burst of states ends the stream.
  RobotState s = smallForestStart();
  for (int k = 0; k < 40 && !first->ended(); ++k) (void)first->sendState(s);
  const auto ended = first->waitEnded(5s);
  ASSERT_TRUE(ended.has_value());
  EXPECT_EQ(ended->code, grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(ended->message.find("server.limits.messages_per_s"), std::string::npos) << ended->message;
  // Plan calls count too: the tool's burst is refused past its bucket.
  client::Client tool(server.address(), withToken("tool"));
  v1::PlanRequest bad;  // refused at once for its missing map; only the limit matters here
  int exhausted = 0;
  for (int k = 0; k < 40; ++k) {
    v1::PlanResponse r;
    exhausted += tool.plan(bad, r, 5s).code == grpc::StatusCode::RESOURCE_EXHAUSTED ? 1 : 0;
  }
  EXPECT_GE(exhausted, 15);
  const std::string page = fetchMetrics(metrics_port);
  EXPECT_NE(page.find("tseasl_limit_refusals_total{limit=\"streams\"} 1"), std::string::npos) << page;
  EXPECT_NE(page.find("tseasl_limit_refusals_total{limit=\"messages_per_s\"}"), std::string::npos) << page;
}

}  // namespace
}  // namespace tseasl::test
