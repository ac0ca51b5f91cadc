// The keys a route must be signed with on this robot: robot.toml [security] trusted_keys plus
// any `--trusted-key` files. Shared by `swath-exec install` and `swath-exec run`.
#pragma once

#include <string>
#include <vector>

#include "executor/app/robot_config.hpp"
#include "formats/route/route_codec.hpp"

namespace swath::exec::cli {

// `config` null: no robot.toml, only `extra_files`. Throws std::runtime_error (the CLI's
// one-line failure) naming the file and what is wrong with it: unreadable, or not one
// `swath-ed25519-public <64 hex>` line.
std::vector<Ed25519PublicKey> load_trusted_keys(const RobotConfig* config,
                                                const std::string& config_path,
                                                const std::vector<std::string>& extra_files);

}  // namespace swath::exec::cli
