// Mission checkpoints written off the control thread. save() and clear() copy the request into
// a slot reserved at construction and wake a writer thread that does the file I/O
// (CheckpointStore: temp file, fsync, rename, fsync of the folder). On this machine's ext4 a
// save takes 0.5 ms typically and 12-20 ms at p99/max, more on a robot's SD card under the
// mission log's writes: too long for a 20 Hz cycle to wait on. The latest request wins (a
// checkpoint superseded before the thread got to it is never written, as before when saves were
// at most once per period). save() and clear() allocate nothing, throw nothing and never wait
// for the disk; the destructor carries out what is pending, then joins.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

#include "executor/mission/checkpoint/checkpoint.hpp"

namespace swath::exec {

class CheckpointWriter {
 public:
  // `max_deferred`: the largest deferred list save() takes (the slots are reserved for it).
  CheckpointWriter(CheckpointStore& store, std::size_t max_deferred);
  ~CheckpointWriter();
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  void save(const Checkpoint& c);
  void clear();
  // Blocks until every request so far has been carried out (tests; before reading the file).
  void wait_idle();
  // Saves or clears the store refused, and saves too large for the slot.
  std::uint64_t failures() const { return failures_.load(std::memory_order_relaxed); }

 private:
  enum class Request : std::uint8_t { none, save, clear };
  void run();

  CheckpointStore& store_;
  std::size_t max_deferred_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  Request pending_ = Request::none;
  bool busy_ = false, stop_ = false;
  Checkpoint slot_;     // the pending save, guarded by mutex_
  Checkpoint writing_;  // the writer thread's copy
  std::atomic<std::uint64_t> failures_{0};
  std::thread thread_;  // last: started once every member above exists
};

}  // namespace swath::exec
