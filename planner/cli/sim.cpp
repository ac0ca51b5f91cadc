// Placeholder until the sim command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "planner/cli/commands.hpp"

namespace swath::cli {

void add_sim(CLI::App& app) {
  app.add_subcommand("sim", "(sim: not implemented yet)")->callback([] {
    throw std::runtime_error("'sim' is not implemented yet in this build");
  });
}

}  // namespace swath::cli
