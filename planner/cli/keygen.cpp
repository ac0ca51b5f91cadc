// `swath keygen -o PREFIX [--force]`: an Ed25519 key pair for signing routes: PREFIX.key
// (secret, mode 0600, for `swath plan --key`) and PREFIX.pub (for `swath-exec install
// --trusted-key`).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "formats/route/route_codec.hpp"
#include "planner/cli/commands.hpp"

namespace swath::cli {
namespace {

struct KeygenArgs {
  std::string prefix;
  bool force = false;
};

void write_key_file(const std::string& path, const std::string& text, mode_t mode, bool force) {
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (force ? O_TRUNC : O_EXCL);
  const int fd = ::open(path.c_str(), flags, mode);
  if (fd < 0) {
    throw std::runtime_error(path + ": " + std::strerror(errno) +
                             (errno == EEXIST ? " (use --force to replace it)" : ""));
  }
  const bool ok = ::fchmod(fd, mode) == 0 &&
                  ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  if (!ok) throw std::runtime_error(path + ": write failed: " + std::strerror(saved));
}

void run_keygen(const KeygenArgs& args) {
  const Ed25519Keypair kp = generate_keypair();
  write_key_file(args.prefix + ".key", format_secret_key(kp.secret_key), 0600, args.force);
  write_key_file(args.prefix + ".pub", format_public_key(kp.public_key), 0644, args.force);
  std::printf("wrote %s.key (secret) and %s.pub\n", args.prefix.c_str(), args.prefix.c_str());
}

}  // namespace

void add_keygen(CLI::App& app) {
  auto args = std::make_shared<KeygenArgs>();
  CLI::App* sub = app.add_subcommand("keygen", "Generate an Ed25519 key pair for signing routes");
  sub->add_option("-o,--output", args->prefix, "writes PREFIX.key and PREFIX.pub")->required();
  sub->add_flag("--force", args->force, "replace existing key files");
  sub->callback([args] { run_keygen(*args); });
}

}  // namespace swath::cli
