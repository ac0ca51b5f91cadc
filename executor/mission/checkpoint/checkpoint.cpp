#include "executor/mission/checkpoint/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace swath::exec {

namespace {

// FNV-1a over the text before the last line: detects a torn or edited file.
std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}

bool write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

constexpr const char* kMagic = "swath-checkpoint 1\n";

}  // namespace

const char* to_string(CheckpointLoad s) {
  switch (s) {
    case CheckpointLoad::none: return "none";
    case CheckpointLoad::loaded: return "loaded";
    case CheckpointLoad::other_route: return "other_route";
    case CheckpointLoad::corrupt: return "corrupt";
  }
  return "?";
}

CheckpointStore::CheckpointStore(std::filesystem::path dir, std::size_t max_deferred)
    : dir_(std::move(dir)),
      path_(dir_ / kFileName),
      path_str_(path_.string()),
      temp_str_(path_str_ + ".tmp"),
      dir_str_(dir_.string()),
      max_deferred_(max_deferred),
      buffer_(256 + 24 * max_deferred) {}

bool CheckpointStore::save(const Checkpoint& c) {
  if (c.deferred.size() > max_deferred_) return false;
  char* const b = buffer_.data();
  const std::size_t cap = buffer_.size();
  std::size_t n = 0;
  auto put = [&](int w) {
    if (w < 0 || static_cast<std::size_t>(w) >= cap - n) return false;
    n += static_cast<std::size_t>(w);
    return true;
  };
  bool ok = put(std::snprintf(b + n, cap - n, "%splan_hash %016" PRIx64 "\nnext_goal %" PRIu32
                              "\ngoals_reached %" PRIu32 "\ngoals_dropped %" PRIu32
                              "\npostponements %" PRIu32 "\ndockings %" PRIu32 "\ndeferred %zu",
                              kMagic, c.plan_hash, c.next_goal_index, c.goals_reached,
                              c.goals_dropped, c.postponements, c.dockings, c.deferred.size()));
  for (const auto& d : c.deferred) {
    ok = ok && put(std::snprintf(b + n, cap - n, " %" PRIu32 ":%" PRIu32, d.waypoint_index, d.postponements));
  }
  ok = ok && put(std::snprintf(b + n, cap - n, "\n"));
  const std::uint64_t sum = fnv1a(b, n);
  ok = ok && put(std::snprintf(b + n, cap - n, "check %016" PRIx64 "\n", sum));
  if (!ok) return false;

  const int fd = ::open(temp_str_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  const bool written = write_all(fd, b, n) && ::fsync(fd) == 0;
  ::close(fd);
  if (!written || ::rename(temp_str_.c_str(), path_str_.c_str()) != 0) {
    ::unlink(temp_str_.c_str());
    return false;
  }
  return fsync_dir(dir_str_);
}

bool CheckpointStore::clear() {
  if (::unlink(path_str_.c_str()) != 0 && errno != ENOENT) return false;
  return fsync_dir(dir_str_);
}

CheckpointLoad CheckpointStore::load(PlanHash expected, Checkpoint& out, std::string* why) const {
  auto fail = [&](CheckpointLoad s, const std::string& msg) {
    if (why) *why = path_str_ + ": " + msg;
    return s;
  };
  std::ifstream in(path_, std::ios::binary);
  if (!in) return CheckpointLoad::none;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto last = text.rfind("check ");
  if (text.rfind(kMagic, 0) != 0 || last == std::string::npos) return fail(CheckpointLoad::corrupt, "not a checkpoint");
  std::uint64_t sum = 0;
  if (std::sscanf(text.c_str() + last, "check %16" SCNx64, &sum) != 1 || sum != fnv1a(text.data(), last)) {
    return fail(CheckpointLoad::corrupt, "checksum mismatch (torn or edited file)");
  }
  Checkpoint c;
  std::size_t count = 0;
  int used = 0;
  if (std::sscanf(text.c_str() + std::strlen(kMagic),
                  "plan_hash %16" SCNx64 " next_goal %" SCNu32 " goals_reached %" SCNu32
                  " goals_dropped %" SCNu32 " postponements %" SCNu32 " dockings %" SCNu32
                  " deferred %zu%n",
                  &c.plan_hash, &c.next_goal_index, &c.goals_reached, &c.goals_dropped,
                  &c.postponements, &c.dockings, &count, &used) != 7) {
    return fail(CheckpointLoad::corrupt, "malformed fields");
  }
  const char* p = text.c_str() + std::strlen(kMagic) + used;
  if (count > max_deferred_) return fail(CheckpointLoad::corrupt, "too many deferred goals");
  for (std::size_t i = 0; i < count; ++i) {
    DeferredGoal d;
    int k = 0;
    if (std::sscanf(p, " %" SCNu32 ":%" SCNu32 "%n", &d.waypoint_index, &d.postponements, &k) != 2) {
      return fail(CheckpointLoad::corrupt, "malformed deferred goal " + std::to_string(i));
    }
    p += k;
    c.deferred.push_back(d);
  }
  if (c.plan_hash != expected) {
    char msg[96];
    std::snprintf(msg, sizeof msg, "belongs to route %016" PRIx64 ", not %016" PRIx64, c.plan_hash, expected);
    return fail(CheckpointLoad::other_route, msg);
  }
  out = std::move(c);
  return CheckpointLoad::loaded;
}

}  // namespace swath::exec
