#include "executor/mission/checkpoint/checkpoint.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

namespace swath::exec {
namespace {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char tmpl[] = "/tmp/swath-ckpt-XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

Checkpoint sample() {
  Checkpoint c;
  c.plan_hash = 0xfeedface12345678ull;
  c.next_goal_index = 417;
  c.goals_reached = 400;
  c.goals_dropped = 1;
  c.postponements = 5;
  c.dockings = 2;
  c.deferred = {{120, 1}, {133, 2}};
  return c;
}

TEST(Checkpoint, RoundTripsAndSurvivesANewStore) {
  TempDir dir;
  ASSERT_TRUE(CheckpointStore(dir.path).save(sample()));
  Checkpoint back;
  EXPECT_EQ(CheckpointStore(dir.path).load(sample().plan_hash, back), CheckpointLoad::loaded);
  EXPECT_EQ(back, sample());
  EXPECT_FALSE(std::filesystem::exists(dir.path / "mission.checkpoint.tmp"));
}

TEST(Checkpoint, NoFileIsNone) {
  TempDir dir;
  Checkpoint c;
  EXPECT_EQ(CheckpointStore(dir.path).load(1, c), CheckpointLoad::none);
}

TEST(Checkpoint, ACheckpointOfAnotherRouteIsRefusedAndLeftAlone) {
  TempDir dir;
  CheckpointStore store(dir.path);
  ASSERT_TRUE(store.save(sample()));
  const auto before = std::filesystem::last_write_time(store.path());
  Checkpoint c;
  std::string why;
  EXPECT_EQ(store.load(0x1111, c, &why), CheckpointLoad::other_route);
  EXPECT_NE(why.find("feedface12345678"), std::string::npos) << why;
  EXPECT_EQ(c, Checkpoint{});  // nothing applied
  EXPECT_TRUE(std::filesystem::exists(store.path()));
  EXPECT_EQ(std::filesystem::last_write_time(store.path()), before);
}

TEST(Checkpoint, ATornOrEditedFileIsCorrupt) {
  TempDir dir;
  CheckpointStore store(dir.path);
  ASSERT_TRUE(store.save(sample()));
  std::string text;
  {
    std::ifstream in(store.path());
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto rewrite = [&](const std::string& t) {
    std::ofstream(store.path(), std::ios::trunc) << t;
  };
  Checkpoint c;
  rewrite(text.substr(0, text.size() / 2));
  EXPECT_EQ(store.load(sample().plan_hash, c), CheckpointLoad::corrupt);
  std::string edited = text;
  edited.replace(edited.find("next_goal 417"), 13, "next_goal 999");
  rewrite(edited);
  std::string why;
  EXPECT_EQ(store.load(sample().plan_hash, c, &why), CheckpointLoad::corrupt);
  EXPECT_NE(why.find("checksum"), std::string::npos);
  rewrite("garbage");
  EXPECT_EQ(store.load(sample().plan_hash, c), CheckpointLoad::corrupt);
}

TEST(Checkpoint, ALeftOverTempFileFromACrashDoesNotReplaceTheCheckpoint) {
  TempDir dir;
  CheckpointStore store(dir.path);
  ASSERT_TRUE(store.save(sample()));
  std::ofstream(dir.path / "mission.checkpoint.tmp") << "swath-checkpoint 1\nplan_hash 00";
  Checkpoint c;
  EXPECT_EQ(store.load(sample().plan_hash, c), CheckpointLoad::loaded);
  EXPECT_EQ(c, sample());
  Checkpoint next = sample();
  next.next_goal_index = 418;
  ASSERT_TRUE(store.save(next));  // the stale temp file is simply overwritten
  EXPECT_EQ(store.load(sample().plan_hash, c), CheckpointLoad::loaded);
  EXPECT_EQ(c.next_goal_index, 418u);
}

TEST(Checkpoint, AProcessKilledWhileSavingLeavesAValidCheckpoint) {
  TempDir dir;
  ASSERT_TRUE(CheckpointStore(dir.path).save(sample()));
  const pid_t pid = ::fork();
  if (pid == 0) {
    CheckpointStore s(dir.path);
    Checkpoint c = sample();
    for (std::uint32_t i = 0;; ++i) {
      c.next_goal_index = 1000 + i;
      s.save(c);
    }
  }
  ::usleep(30000);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  Checkpoint c;
  EXPECT_EQ(CheckpointStore(dir.path).load(sample().plan_hash, c), CheckpointLoad::loaded);
  EXPECT_GE(c.next_goal_index, 417u);
}

TEST(Checkpoint, SaveFailsCleanlyWhenTooLargeOrUnwritable) {
  TempDir dir;
  CheckpointStore small(dir.path, 1);
  EXPECT_FALSE(small.save(sample()));
  CheckpointStore nowhere("/nonexistent/dir");
  EXPECT_FALSE(nowhere.save(sample()));
}

TEST(Checkpoint, ClearRemovesIt) {
  TempDir dir;
  CheckpointStore store(dir.path);
  ASSERT_TRUE(store.save(sample()));
  EXPECT_TRUE(store.clear());
  Checkpoint c;
  EXPECT_EQ(store.load(sample().plan_hash, c), CheckpointLoad::none);
  EXPECT_TRUE(store.clear());
}

}  // namespace
}  // namespace swath::exec
