// Placeholder until the inspect command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "planner/cli/commands.hpp"

namespace swath::cli {

void add_inspect(CLI::App& app) {
  app.add_subcommand("inspect", "(inspect: not implemented yet)")->callback([] {
    throw std::runtime_error("'inspect' is not implemented yet in this build");
  });
}

}  // namespace swath::cli
