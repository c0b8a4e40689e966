#include "server.hpp"

#include "tseasl/core/error.hpp"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/security/tls_certificate_provider.h>
#include <grpcpp/security/tls_credentials_options.h>
#include <openssl/bio.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

namespace tseasl::server {

namespace {

std::string readFile(const std::string& file, const std::string& key) {
  std::ifstream in(file);
  if (!in) throw Error(key + ": cannot read '" + file + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The TLS files are checked here, so that a wrong file is a clear error at start rather than
/// handshakes failing later (the file watcher itself only logs).
void checkTlsFiles(const TlsOptions& tls) {
  const auto bio = [](const std::string& pem) {
    return std::unique_ptr<BIO, decltype(&BIO_free)>(
        BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())), &BIO_free);
  };
  const std::string cert_pem = readFile(tls.cert_file, "server.tls.cert_file");
  const std::string key_pem = readFile(tls.key_file, "server.tls.key_file");
  auto cert_bio = bio(cert_pem);
  std::unique_ptr<X509, decltype(&X509_free)> cert(
      PEM_read_bio_X509(cert_bio.get(), nullptr, nullptr, nullptr), &X509_free);
  if (!cert) throw Error("server.tls.cert_file: '" + tls.cert_file + "' holds no PEM certificate");
  auto key_bio = bio(key_pem);
  std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> key(
      PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, nullptr), &EVP_PKEY_free);
  if (!key) throw Error("server.tls.key_file: '" + tls.key_file + "' holds no (unencrypted) PEM private key");
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    throw Error("server.tls: the key in '" + tls.key_file + "' does not belong to the certificate in '" +
                tls.cert_file + "'");
  }
  if (!tls.client_ca_file.empty()) {
    const std::string ca_pem = readFile(tls.client_ca_file, "server.tls.client_ca_file");
    auto ca_bio = bio(ca_pem);
    std::unique_ptr<X509, decltype(&X509_free)> ca(PEM_read_bio_X509(ca_bio.get(), nullptr, nullptr, nullptr),
                                                   &X509_free);
    if (!ca) throw Error("server.tls.client_ca_file: '" + tls.client_ca_file + "' holds no PEM certificate");
  }
}

std::shared_ptr<grpc::ServerCredentials> serverCredentials(const ServerOptions& o) {
  if (!o.tls.enabled()) {
    if (!isLoopbackAddress(o.listen)) {
      if (!o.allow_insecure) {
        throw Error("server.listen: '" + o.listen +
                    "' is not a loopback address: serve it with server.tls, or set server.allow_insecure: "
                    "true to accept plaintext there");
      }
      spdlog::warn(
          "serving PLAINTEXT on {} (server.allow_insecure): anyone on the network can read the "
          "traffic and, without server.auth, act as any robot",
          o.listen);
    }
    return grpc::InsecureServerCredentials();
  }
  checkTlsFiles(o.tls);
  namespace tls = grpc::experimental;
  auto provider = std::make_shared<tls::FileWatcherCertificateProvider>(
      o.tls.key_file, o.tls.cert_file, o.tls.client_ca_file, static_cast<unsigned>(o.tls.reload_interval_s));
  tls::TlsServerCredentialsOptions options(provider);
  options.watch_identity_key_cert_pairs();
  if (!o.tls.client_ca_file.empty()) options.watch_root_certs();
  if (o.tls.client_auth == "require") {
    options.set_cert_request_type(GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  } else if (o.tls.client_auth == "request") {
    options.set_cert_request_type(GRPC_SSL_REQUEST_CLIENT_CERTIFICATE_AND_VERIFY);
  } else {
    options.set_cert_request_type(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  }
  return tls::TlsServerCredentials(options);
}

}  // namespace

Server::Server(std::shared_ptr<const host::Registry> registry, const ServerOptions& options)
    : options_(options) {
  try {
    metrics_ = std::make_unique<Metrics>(options.metrics_listen);
  } catch (const std::exception& e) {
    throw Error("server.metrics_listen: cannot serve metrics on '" + options.metrics_listen +
                "': " + e.what());
  }
  pool_ = std::make_unique<WorkerPool>(options.planning_threads,
                                       static_cast<std::size_t>(options.max_queued_plans),
                                       [metrics = metrics_.get()](const std::string& what) {
                                         metrics->taskFailed();
                                         spdlog::error("a task on the worker pool failed: {}", what);
                                       });
  service_ = std::make_unique<PlannerService>(std::move(registry), options, *metrics_, *pool_);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options.listen, serverCredentials(options), &port_);
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  builder.RegisterService(service_.get());
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) throw Error("server.listen: cannot listen on '" + options.listen + "'");
  if (options.replica_id.empty()) {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "localhost");
    service_->setReplicaId(std::string(host) + ":" + std::to_string(port_));
  } else {
    service_->setReplicaId(options.replica_id);
  }
  server_->GetHealthCheckService()->SetServingStatus(true);
  spdlog::info("serving tseasl.v1.Planner on port {} as '{}' ({}, authentication {}, {} planning threads{})",
               port_, service_->replicaId(),
               options.tls.enabled() ? "TLS, client certificates: " + options.tls.client_auth : "plaintext",
               options.tokens_file.empty() ? "off" : "by " + options.tokens_file, options.planning_threads,
               options.metrics_listen.empty() ? "" : ", metrics on port " + metrics_->boundAddress());
}

Server::~Server() {
  if (server_) {
    server_->Shutdown(std::chrono::system_clock::now());
    server_->Wait();
  }
  pool_.reset();  // finishes queued cycles; their streams are gone and drop the results
}

void Server::drain() {
  spdlog::info("draining (up to {} s)", options_.drain_timeout_s);
  server_->GetHealthCheckService()->SetServingStatus(false);
  service_->beginDrain();
  const auto deadline =
      std::chrono::system_clock::now() + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                             std::chrono::duration<double>(options_.drain_timeout_s));
  // Shutdown stops new calls at once and cancels what is still open at the deadline.
  server_->Shutdown(deadline);
}

void Server::reload() {
  if (const std::string problem = service_->authenticator().reload(); !problem.empty()) {
    spdlog::error("reload: kept the previous identities: {}", problem);
  } else if (service_->authenticator().enabled()) {
    spdlog::info("reload: identities re-read from {}", options_.tokens_file);
  }
  if (options_.tls.enabled()) {
    spdlog::info("reload: TLS files are watched and re-read within {} s of a change",
                 options_.tls.reload_interval_s);
  }
}

void Server::wait() {
  server_->Wait();
}

}  // namespace tseasl::server
