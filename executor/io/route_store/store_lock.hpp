// Who may change the active route of a store: `swath-exec run` holds DIR/run.lock (an exclusive
// flock) for as long as it drives; an install takes it for the moment it writes. The kernel
// releases it when the holder exits, however it exits, so a killed run never leaves the store
// locked, and "a mission is running" is a question the kernel answers about a live process.
#pragma once

#include <filesystem>
#include <optional>

#include "executor/io/route_store/route_store.hpp"
#include "formats/geo/result.hpp"

namespace swath::exec {

class StoreLock {
 public:
  static constexpr const char* kFileName = "run.lock";
  // One try: the lock, nullopt when another process holds it, or an error (the folder or the
  // file cannot be created).
  static Result<std::optional<StoreLock>> try_acquire(const std::filesystem::path& dir);
  // Tries every 50 ms for `timeout_ms`; an error naming the file when it stays held.
  static Result<StoreLock> acquire(const std::filesystem::path& dir, int timeout_ms);
  // True when another process holds the lock now (a mission is running on this store).
  static Result<bool> held_elsewhere(const std::filesystem::path& dir);

  StoreLock(StoreLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  StoreLock& operator=(StoreLock&&) = delete;
  StoreLock(const StoreLock&) = delete;
  ~StoreLock();

 private:
  explicit StoreLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

// What `swath-exec install` and `swath-exec receive` both do to change the active route: take
// the lock, then RouteStore::install. While another process holds the lock (a mission is
// running) nothing is written: the error says so and `mission_running`, if given, is set.
Result<InstallReport> install_when_idle(RouteStore& store, std::span<const std::uint8_t> route_bytes,
                                        const RouteStore::StepHook& on_step = {}, bool* mission_running = nullptr);

}  // namespace swath::exec
