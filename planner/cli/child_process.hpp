// Child processes for the commands that drive the project's other binaries (swath sim runs
// swath-sim, swath campaign runs swath plan, swath-draw-scenario and swath sim).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace swath::cli {

// Starts argv[0] with its arguments; stdout and stderr go to `log` when one is given, else they
// are inherited. Returns the child's pid; throws std::runtime_error when fork fails.
pid_t spawn(const std::vector<std::string>& argv, const std::filesystem::path& log = {});
// A waitpid() status as an exit code: the code, or 128 + the signal.
int exit_code(int status);
// spawn() and wait: the child's exit code.
int run_child(const std::vector<std::string>& argv, const std::filesystem::path& log = {});

}  // namespace swath::cli
