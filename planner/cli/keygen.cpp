// Placeholder until the keygen command lands; it says so instead of pretending to work.
#include <stdexcept>

#include "planner/cli/commands.hpp"

namespace swath::cli {

void add_keygen(CLI::App& app) {
  app.add_subcommand("keygen", "(keygen: not implemented yet)")->callback([] {
    throw std::runtime_error("'keygen' is not implemented yet in this build");
  });
}

}  // namespace swath::cli
