// Placeholder until the run command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "executor/cli/commands.hpp"

namespace swath::exec::cli {

void add_run(CLI::App& app) {
  app.add_subcommand("run", "(run: not implemented yet)")->callback([] {
    throw std::runtime_error("'run' is not implemented yet in this build");
  });
}

}  // namespace swath::exec::cli
