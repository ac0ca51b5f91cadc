// Placeholder until the plan command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "planner/cli/commands.hpp"

namespace swath::cli {

void add_plan(CLI::App& app) {
  app.add_subcommand("plan", "(plan: not implemented yet)")->callback([] {
    throw std::runtime_error("'plan' is not implemented yet in this build");
  });
}

}  // namespace swath::cli
