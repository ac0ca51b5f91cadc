// Placeholder until the prepare command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "planner/cli/commands.hpp"

namespace swath::cli {

void add_prepare(CLI::App& app) {
  app.add_subcommand("prepare", "(prepare: not implemented yet)")->callback([] {
    throw std::runtime_error("'prepare' is not implemented yet in this build");
  });
}

}  // namespace swath::cli
