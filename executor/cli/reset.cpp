// `swath-exec reset [--config robot.toml] [--socket PATH]`: the operator's deliberate reset of
// the latched faults of a running `swath-exec run` (ISO 13850: clearing an e-stop does not by
// itself restart the machine; this command is the operator's act that does). Prints the
// executor's one-line answer: what was cleared, or why not (the e-stop still pressed).
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "executor/app/robot_config.hpp"
#include "executor/cli/commands.hpp"
#include "executor/cli/control_socket.hpp"

namespace swath::exec::cli {

namespace {

struct ResetArgs {
  std::string config, socket;
};

// --socket, else robot.toml's [status] socket, else the default.
std::string socket_path(const ResetArgs& a) {
  if (!a.socket.empty()) return a.socket;
  if (a.config.empty()) return RobotConfig{}.status_socket;
  auto config = load_robot_config(a.config);
  if (!config) throw std::runtime_error(config.error());
  return config->status_socket;
}

void reset(const ResetArgs& a) {
  const std::string path = socket_path(a);
  auto answer = control_request(path, "reset", 2.0);
  if (!answer) {
    throw std::runtime_error("no executor answers on " + answer.error() +
                             "; check that `swath-exec run` is running and uses this socket ([status] socket "
                             "in robot.toml, or --socket)");
  }
  std::printf("%s\n", answer->c_str());
  if (answer->rfind("refused", 0) == 0) throw std::runtime_error("the reset was refused");
}

}  // namespace

void add_reset(CLI::App& app) {
  auto args = std::make_shared<ResetArgs>();
  auto* sub = app.add_subcommand(
      "reset", "the operator's reset of a running executor's latched faults (e-stop, base faults, geofence, parked)");
  sub->add_option("--config", args->config, "robot.toml (its [status] socket)");
  sub->add_option("--socket", args->socket, "the executor's control socket (overrides robot.toml)");
  sub->callback([args] { reset(*args); });
}

}  // namespace swath::exec::cli
