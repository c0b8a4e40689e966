#pragma once
// The command-line flags of a client's channel (CLI11), shared by tseasl, tseasl-sim,
// tseasl_stability and the Warthog adapter so that they read the same way everywhere:
//   --tls  --tls-ca FILE  --tls-cert FILE  --tls-key FILE  --tls-server-name NAME  --token-file FILE

#include "tseasl/client/client.hpp"

#include <CLI/CLI.hpp>

namespace tseasl::client {

inline void addChannelFlags(CLI::App& app, ChannelOptions& options) {
  app.add_flag("--tls", options.tls, "Connect with TLS, trusting the system's CA roots (or --tls-ca)");
  app.add_option("--tls-ca", options.ca_file, "PEM CA bundle the server's certificate must chain to (TLS)")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-cert", options.cert_file, "PEM client certificate for mutual TLS (with --tls-key)")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", options.key_file, "PEM private key of --tls-cert")->check(CLI::ExistingFile);
  app.add_option("--tls-server-name", options.server_name,
                 "Check the server's certificate against this name instead of the address's host");
  app.add_option("--token-file", options.token_file, "File holding the bearer token to authenticate with")
      ->check(CLI::ExistingFile);
}

}  // namespace tseasl::client
