// The checkpoint writer on a real folder: what it writes is what CheckpointStore reads back,
// the latest request wins, clear() removes the file, the destructor writes what is pending, and
// save()/clear() allocate nothing once constructed.
#include "executor/app/checkpoint_writer.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "executor/mission/bt/alloc_counter.hpp"

namespace swath::exec {
namespace {

class CheckpointWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/swath-ckpt-writer-XXXXXX";
    dir_ = ::mkdtemp(tmpl);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  static Checkpoint at(std::uint32_t next, std::uint32_t deferred) {
    Checkpoint c;
    c.plan_hash = 0xABCD;
    c.next_goal_index = next;
    c.goals_reached = next;
    for (std::uint32_t i = 0; i < deferred; ++i) c.deferred.push_back({i, 1});
    return c;
  }
  Checkpoint read() const {
    Checkpoint c;
    EXPECT_EQ(CheckpointStore(dir_).load(0xABCD, c), CheckpointLoad::loaded);
    return c;
  }
  std::filesystem::path dir_;
};

TEST_F(CheckpointWriterTest, WritesWhatTheStoreReadsBack) {
  CheckpointStore store(dir_, 64);
  CheckpointWriter w(store, 64);
  const Checkpoint c = at(17, 3);
  w.save(c);
  w.wait_idle();
  EXPECT_EQ(read(), c);
  EXPECT_EQ(w.failures(), 0u);
}

TEST_F(CheckpointWriterTest, TheLatestRequestWins) {
  CheckpointStore store(dir_, 64);
  CheckpointWriter w(store, 64);
  for (std::uint32_t i = 1; i <= 200; ++i) w.save(at(i, i % 7));
  w.wait_idle();
  EXPECT_EQ(read(), at(200, 200 % 7));
  w.clear();
  w.wait_idle();
  EXPECT_FALSE(std::filesystem::exists(dir_ / CheckpointStore::kFileName));
  w.save(at(5, 0));
  w.clear();  // before the thread got to the save, or after: either way no file is left
  w.wait_idle();
  EXPECT_FALSE(std::filesystem::exists(dir_ / CheckpointStore::kFileName));
}

TEST_F(CheckpointWriterTest, TheDestructorWritesWhatIsPending) {
  {
    CheckpointStore store(dir_, 64);
    CheckpointWriter w(store, 64);
    w.save(at(9, 2));
  }
  EXPECT_EQ(read(), at(9, 2));
}

TEST_F(CheckpointWriterTest, SaveAndClearAllocateNothing) {
  CheckpointStore store(dir_, 64);
  CheckpointWriter w(store, 64);
  const Checkpoint big = at(3, 64), small = at(4, 1);
  const long before = swath::testing::allocations();
  for (int i = 0; i < 50; ++i) {
    w.save(i % 2 ? big : small);
    if (i % 10 == 9) w.clear();
  }
  w.wait_idle();
  EXPECT_EQ(swath::testing::allocations() - before, 0);
}

TEST_F(CheckpointWriterTest, RefusalsAreCounted) {
  CheckpointStore store(dir_, 64);
  CheckpointWriter w(store, 4);
  w.save(at(1, 5));  // larger than the slot: refused without copying
  EXPECT_EQ(w.failures(), 1u);
  std::filesystem::remove_all(dir_);  // the folder is gone: the store cannot write
  w.save(at(2, 1));
  w.wait_idle();
  EXPECT_EQ(w.failures(), 2u);
}

}  // namespace
}  // namespace swath::exec
