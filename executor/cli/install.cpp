// Placeholder until the install command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "executor/cli/commands.hpp"

namespace swath::exec::cli {

void add_install(CLI::App& app) {
  app.add_subcommand("install", "(install: not implemented yet)")->callback([] {
    throw std::runtime_error("'install' is not implemented yet in this build");
  });
}

}  // namespace swath::exec::cli
