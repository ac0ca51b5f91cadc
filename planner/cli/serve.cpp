// `swath serve [SITES_DIR] [--port P] [--host H] [-o OUT] [--key SECRET_KEY]`: the office
// review page for a sites folder (planner/serve/). Prints the URL on stdout, requests and
// re-plan progress go to the page; stops on Ctrl-C.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "planner/cli/commands.hpp"
#include "planner/serve/server.hpp"

namespace swath::cli {

void add_serve(CLI::App& app) {
  auto opt = std::make_shared<serve::ServeOptions>();
  auto key = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("serve", "the office review page for a sites folder (see, check, correct, re-plan)");
  cmd->add_option("SITES_DIR", opt->sites_dir, "folder of site folders")->capture_default_str();
  cmd->add_option("--port", opt->port, "TCP port (0: any free port)")->check(CLI::Range(0, 65535))->capture_default_str();
  cmd->add_option("--host", opt->host, "address to listen on")->capture_default_str();
  cmd->add_option("-o,--out", opt->out_dir, "outputs, one folder per site (as swath plan -o OUT/NAME)")->capture_default_str();
  cmd->add_option("--key", *key, "Ed25519 secret key file (swath keygen): re-planned routes are signed");
  cmd->callback([opt, key, &app] {
    if (!std::filesystem::is_directory(opt->sites_dir)) {
      throw std::runtime_error(opt->sites_dir.string() + ": no such sites folder");
    }
    if (!key->empty()) {
      if (!std::filesystem::is_regular_file(*key)) throw std::runtime_error("--key " + *key + ": no such file");
      opt->signing_key = std::filesystem::absolute(*key);
    }
    opt->web_dir = SWATH_SERVE_WEB_DIR;
    opt->leaflet_dir = SWATH_LEAFLET_DIR;
    opt->swath_binary = std::filesystem::read_symlink("/proc/self/exe");
    // Flashing is offered only when this binary has the command (it is added separately).
    for (const CLI::App* sub : app.get_subcommands({})) opt->flash_command = opt->flash_command || sub->get_name() == "flash";
    if (!std::filesystem::is_regular_file(opt->leaflet_dir / "leaflet.js")) {
      throw std::runtime_error(opt->leaflet_dir.string() + "/leaflet.js missing: install libjs-leaflet (scripts/install-deps)");
    }
    serve::serve(*opt);
  });
}

}  // namespace swath::cli
