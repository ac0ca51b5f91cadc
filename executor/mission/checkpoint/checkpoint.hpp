// Mission progress that survives a reboot or a power cut: the route's plan hash, the goal to
// resume at and the deferred goals. Written atomically (temp file, fsync, rename, fsync of the
// directory), so a reader sees the old checkpoint or the new one, never a mix. save() formats
// into a buffer reserved at construction: it allocates nothing and throws nothing.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "formats/route/route.hpp"

namespace swath::exec {

struct DeferredGoal {
  std::uint32_t waypoint_index = 0;
  std::uint32_t postponements = 0;
  friend bool operator==(const DeferredGoal&, const DeferredGoal&) = default;
};

struct Checkpoint {
  PlanHash plan_hash = 0;
  std::uint32_t next_goal_index = 0;  // index into Route::waypoints
  std::uint32_t goals_reached = 0;
  std::uint32_t goals_dropped = 0;
  std::uint32_t postponements = 0;  // total so far
  std::uint32_t dockings = 0;
  std::vector<DeferredGoal> deferred;  // goals postponed to the back of the queue, in order
  friend bool operator==(const Checkpoint&, const Checkpoint&) = default;
};

enum class CheckpointLoad : std::uint8_t { none, loaded, other_route, corrupt };
const char* to_string(CheckpointLoad s);

class CheckpointStore {
 public:
  static constexpr const char* kFileName = "mission.checkpoint";
  // `max_deferred` bounds the deferred list a save can hold (the buffer is sized for it).
  explicit CheckpointStore(std::filesystem::path dir, std::size_t max_deferred = 4096);

  // A checkpoint of another route (plan hash differs) is reported and left on disk untouched.
  CheckpointLoad load(PlanHash expected, Checkpoint& out, std::string* why = nullptr) const;
  // False when the directory is not writable or the checkpoint is larger than reserved.
  bool save(const Checkpoint& c);
  // Removes the checkpoint (mission finished), atomically as well.
  bool clear();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path path_;
  std::string path_str_, temp_str_, dir_str_;
  std::size_t max_deferred_;
  std::vector<char> buffer_;
};

}  // namespace swath::exec
