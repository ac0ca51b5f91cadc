// `swath-exec receive --store DIR [--listen ADDR:PORT] [--config robot.toml] [--trusted-key KEY]...`:
// the robot's service for `swath flash` (executor/io/route_receiver over formats/flash). One
// client at a time, each served to the end of its session; a line per session on stderr.
// SIGINT/SIGTERM end it between sessions (a staged upload stays for a resume).
#include <signal.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "executor/app/robot_config.hpp"
#include "executor/cli/commands.hpp"
#include "executor/cli/trusted_keys.hpp"
#include "executor/io/route_receiver/route_receiver.hpp"

namespace swath::exec::cli {
namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct ReceiveArgs {
  std::string store;
  std::string listen = "0.0.0.0:" + std::to_string(flash::kDefaultPort);
  std::string config;
  std::vector<std::string> trusted_keys;
  double idle_timeout_s = 15.0;
};

ReceiverConfig receiver_config(const ReceiveArgs& args) {
  std::optional<RobotConfig> config;
  if (!args.config.empty()) {
    auto c = load_robot_config(args.config);
    if (!c) throw std::runtime_error(c.error());
    config = std::move(*c);
  }
  ReceiverConfig rc;
  rc.store_dir = args.store;
  rc.trusted_keys = load_trusted_keys(config ? &*config : nullptr, args.config, args.trusted_keys);
  if (config) {
    for (const auto& f : config->security.trusted_key_files) rc.trusted_key_names.push_back(f.string());
  }
  rc.trusted_key_names.insert(rc.trusted_key_names.end(), args.trusted_keys.begin(), args.trusted_keys.end());
  if (!(args.idle_timeout_s > 0.0 && args.idle_timeout_s <= 3600.0)) {
    throw std::runtime_error("--idle-timeout " + std::to_string(args.idle_timeout_s) + ": expected 0 < s <= 3600");
  }
  rc.idle_timeout_ms = static_cast<int>(args.idle_timeout_s * 1000.0);
  return rc;
}

void run_receive(const ReceiveArgs& args) {
  auto at = flash::parse_endpoint(args.listen);
  if (!at) throw std::runtime_error("--listen " + at.error());
  ReceiverConfig rc = receiver_config(args);
  auto listener = flash::Listener::open(*at);
  if (!listener) throw std::runtime_error(listener.error());

  struct sigaction sa{};
  sa.sa_handler = on_signal;  // no SA_RESTART: a signal ends the wait for the next client
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const std::size_t keys = rc.trusted_keys.size();
  const std::string store = rc.store_dir.string();
  RouteReceiver receiver(std::move(rc), [](const std::string& line) {
    std::fprintf(stderr, "swath-exec receive: %s\n", line.c_str());
  });
  std::fprintf(stderr, "swath-exec receive: listening on %s:%u for routes into %s (%s)\n", at->host.c_str(),
               static_cast<unsigned>(listener->port()), store.c_str(),
               keys ? (std::to_string(keys) + " trusted keys: signed routes only").c_str()
                    : "no trusted keys: any intact route");
  while (!g_stop) {
    auto client = listener->accept(-1);
    if (!client) {
      if (!g_stop) std::fprintf(stderr, "swath-exec receive: %s\n", client.error().c_str());
      continue;
    }
    receiver.serve(*client);
  }
  std::fprintf(stderr, "swath-exec receive: stopped\n");
}

}  // namespace

void add_receive(CLI::App& app) {
  auto args = std::make_shared<ReceiveArgs>();
  CLI::App* sub = app.add_subcommand("receive", "Serve `swath flash`: receive routes over TCP into the store");
  sub->add_option("--store", args->store, "the route store directory")->required();
  sub->add_option("--listen", args->listen, "ADDR:PORT to listen on (default 0.0.0.0:7420; port 0: any free)");
  sub->add_option("--config", args->config, "robot.toml: its [security] trusted_keys must have signed a route");
  sub->add_option("--trusted-key", args->trusted_keys, "public key file (swath keygen), repeatable, added to robot.toml's")
      ->allow_extra_args(false);
  sub->add_option("--idle-timeout", args->idle_timeout_s, "drop a client silent for this many seconds (default 15)");
  sub->callback([args] { run_receive(*args); });
}

}  // namespace swath::exec::cli
