// libFuzzer harness: the configuration parser on untrusted YAML (robots, plugins, profiles and
// the server section), and the tokens file's parser (server.auth.tokens_file) on the same bytes. Malformed
// YAML is YAML::Exception from yaml-cpp, everything else must come back as errors in the list; nothing may
// crash.
#include "auth.hpp"
#include "server_options.hpp"

#include "tseasl/core/error.hpp"

#include "tseasl/host/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)tseasl::server::IdentityTable::parse(text, "fuzz");
  } catch (const tseasl::Error&) {
    // a broken tokens file is an error naming what is wrong
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;  // loadConfigFile reports it as "cannot parse"
  }
  std::vector<std::string> errors;
  const tseasl::host::Config config = tseasl::host::parseConfig(root, "/nonexistent", errors);
  (void)tseasl::server::parseServerOptions(config.server, errors);
  return 0;
}
