// `swath-exec install ROUTE --store DIR [--config robot.toml] [--trusted-key KEY]...`: verify
// a route and make it the active one atomically (executor/io/route_store). The route must be
// signed by one of the trusted keys (robot.toml [security] trusted_keys and every --trusted-key)
// when there are any; a refused route leaves the store as it was. While a `swath-exec run` drives
// from the store (it holds STORE/run.lock) the install is refused: never a swap under a mission.
//
// Crash-test hooks (the power-cut test sets them; harmless otherwise):
//   SWATH_INSTALL_PAUSE_AT=N       at install step N print "paused at step N" to stderr
//                                  and wait to be killed
//   SWATH_INSTALL_STEP_DELAY_US=U  sleep U microseconds after every step
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "executor/app/robot_config.hpp"
#include "executor/cli/commands.hpp"
#include "executor/cli/trusted_keys.hpp"
#include "executor/io/route_store/route_store.hpp"
#include "executor/io/route_store/store_lock.hpp"

namespace swath::exec::cli {
namespace {

struct InstallArgs {
  std::string route;
  std::string store;
  std::string config;
  std::vector<std::string> trusted_keys;
};

long env_number(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::strtol(v, nullptr, 10) : -1;
}

void run_install(const InstallArgs& args) {
  std::optional<RobotConfig> config;
  if (!args.config.empty()) {
    auto c = load_robot_config(args.config);
    if (!c) throw std::runtime_error(c.error());
    config = std::move(*c);
  }
  std::vector<Ed25519PublicKey> keys = load_trusted_keys(config ? &*config : nullptr, args.config, args.trusted_keys);
  auto bytes = read_file_bytes(args.route);
  if (!bytes) throw std::runtime_error(bytes.error());

  const long pause_at = env_number("SWATH_INSTALL_PAUSE_AT");
  const long delay_us = env_number("SWATH_INSTALL_STEP_DELAY_US");
  RouteStore::StepHook hook;
  if (pause_at > 0 || delay_us > 0) {
    hook = [pause_at, delay_us](int step) {
      if (step == pause_at) {
        std::fprintf(stderr, "paused at step %d\n", step);
        std::fflush(stderr);
        for (;;) ::pause();
      }
      if (delay_us > 0) ::usleep(static_cast<useconds_t>(delay_us));
    };
  }
  RouteStore store(args.store, std::move(keys));
  auto report = install_when_idle(store, *bytes, hook);
  if (!report) throw std::runtime_error(args.route + ": " + report.error());
  std::printf("installed %s into %s slot %c: plan hash %s, signature %s", args.route.c_str(),
              args.store.c_str(), report->slot, plan_hash_hex(report->plan_hash).c_str(),
              to_string(report->signature));
  if (report->replaced) {
    std::printf(", replaced %s", plan_hash_hex(*report->replaced).c_str());
  }
  std::printf("\n");
}

}  // namespace

void add_install(CLI::App& app) {
  auto args = std::make_shared<InstallArgs>();
  CLI::App* sub = app.add_subcommand(
      "install", "Verify a route (CRC, version, signature) and activate it atomically");
  sub->add_option("ROUTE", args->route, "the .swr route file")->required();
  sub->add_option("--store", args->store, "the route store directory")->required();
  sub->add_option("--config", args->config,
                  "robot.toml: its [security] trusted_keys must have signed the route");
  sub->add_option("--trusted-key", args->trusted_keys,
                  "public key file (swath keygen), repeatable, added to robot.toml's: refuse "
                  "unsigned or foreign-signed routes")
      ->allow_extra_args(false);  // one file per --trusted-key: ROUTE is never taken for a key
  sub->callback([args] { run_install(*args); });
}

}  // namespace swath::exec::cli
