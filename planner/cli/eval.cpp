// Placeholder until the eval command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "planner/cli/commands.hpp"

namespace swath::cli {

void add_eval(CLI::App& app) {
  app.add_subcommand("eval", "(eval: not implemented yet)")->callback([] {
    throw std::runtime_error("'eval' is not implemented yet in this build");
  });
}

}  // namespace swath::cli
