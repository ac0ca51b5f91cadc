// Placeholder until the table command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "planner/cli/commands.hpp"

namespace swath::cli {

void add_table(CLI::App& app) {
  app.add_subcommand("table", "(table: not implemented yet)")->callback([] {
    throw std::runtime_error("'table' is not implemented yet in this build");
  });
}

}  // namespace swath::cli
