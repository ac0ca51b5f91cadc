#include "executor/app/checkpoint_writer.hpp"

namespace swath::exec {

CheckpointWriter::CheckpointWriter(CheckpointStore& store, std::size_t max_deferred)
    : store_(store), max_deferred_(max_deferred) {
  slot_.deferred.reserve(max_deferred);
  writing_.deferred.reserve(max_deferred);
  thread_ = std::thread([this] { run(); });
}

CheckpointWriter::~CheckpointWriter() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void CheckpointWriter::save(const Checkpoint& c) {
  if (c.deferred.size() > max_deferred_) {  // copying it would allocate
    failures_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  {
    const std::lock_guard lock(mutex_);
    slot_ = c;  // within the reserved capacity: no allocation
    pending_ = Request::save;
  }
  wake_.notify_one();
}

void CheckpointWriter::clear() {
  {
    const std::lock_guard lock(mutex_);
    pending_ = Request::clear;
  }
  wake_.notify_one();
}

void CheckpointWriter::wait_idle() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return pending_ == Request::none && !busy_; });
}

void CheckpointWriter::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return pending_ != Request::none || stop_; });
    if (pending_ == Request::none) return;  // stopping with nothing left to write
    const Request r = pending_;
    if (r == Request::save) writing_ = slot_;
    pending_ = Request::none;
    busy_ = true;
    lock.unlock();
    const bool ok = r == Request::save ? store_.save(writing_) : store_.clear();
    if (!ok) failures_.fetch_add(1, std::memory_order_relaxed);
    lock.lock();
    busy_ = false;
    if (pending_ == Request::none) idle_.notify_all();
  }
}

}  // namespace swath::exec
