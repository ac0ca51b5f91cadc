#include "executor/io/route_store/store_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

namespace swath::exec {

Result<std::optional<StoreLock>> StoreLock::try_acquire(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error(dir.string() + ": cannot create store: " + ec.message());
  const std::filesystem::path path = dir / kFileName;
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return make_error(path.string() + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return std::optional<StoreLock>(StoreLock(fd));
  const int e = errno;
  ::close(fd);
  if (e == EWOULDBLOCK) return std::optional<StoreLock>{};
  return make_error(path.string() + ": flock: " + std::strerror(e));
}

Result<StoreLock> StoreLock::acquire(const std::filesystem::path& dir, int timeout_ms) {
  for (int waited_ms = 0;; waited_ms += 50) {
    auto lock = try_acquire(dir);
    if (!lock) return make_error(lock.error());
    if (*lock) return std::move(**lock);
    if (waited_ms >= timeout_ms) {
      return make_error((dir / kFileName).string() + " is held by another process (a swath-exec run driving " +
                        "from this store, or an install) for more than " + std::to_string(timeout_ms) + " ms");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

Result<bool> StoreLock::held_elsewhere(const std::filesystem::path& dir) {
  auto lock = try_acquire(dir);
  if (!lock) return make_error(lock.error());
  return !lock->has_value();
}

Result<InstallReport> install_when_idle(RouteStore& store, std::span<const std::uint8_t> route_bytes,
                                        const RouteStore::StepHook& on_step, bool* mission_running) {
  if (mission_running) *mission_running = false;
  auto lock = StoreLock::try_acquire(store.dir());
  if (!lock) return make_error(lock.error());
  if (!*lock) {
    if (mission_running) *mission_running = true;
    return make_error("a mission is running: " + (store.dir() / StoreLock::kFileName).string() +
                      " is held (swath-exec run); the active route stays");
  }
  return store.install(route_bytes, on_step);
}

StoreLock::~StoreLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace swath::exec
