#include "executor/cli/trusted_keys.hpp"

#include <stdexcept>

namespace swath::exec::cli {

std::vector<Ed25519PublicKey> load_trusted_keys(const RobotConfig* config,
                                                const std::string& config_path,
                                                const std::vector<std::string>& extra_files) {
  std::vector<Ed25519PublicKey> keys;
  if (config) {
    for (const auto& file : config->security.trusted_key_files) {
      auto key = load_public_key(file);
      if (!key) {
        throw std::runtime_error(config_path + ": key 'security.trusted_keys': " + key.error());
      }
      keys.push_back(*key);
    }
  }
  for (const auto& file : extra_files) {
    auto key = load_public_key(file);
    if (!key) throw std::runtime_error("--trusted-key: " + key.error());
    keys.push_back(*key);
  }
  return keys;
}

}  // namespace swath::exec::cli
