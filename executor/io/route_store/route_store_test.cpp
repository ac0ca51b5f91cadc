#include "executor/io/route_store/route_store.hpp"
#include "executor/io/route_store/store_lock.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <fstream>

#include "formats/route/route_test_util.hpp"

namespace swath::exec {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

Bytes route_bytes(const std::string& name, const EncodeOptions& o = {}) {
  Route r = swath::testing::sample_route();
  r.site_name = name;
  return encode_route(r, o).value();
}

class RouteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("route_store_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RouteStoreTest, InstallsIntoAlternatingSlots) {
  RouteStore store(dir_);
  EXPECT_FALSE(store.active_slot());
  auto none = store.load_active();
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().find("no route installed"), std::string::npos);

  const Bytes first = route_bytes("first");
  auto r1 = store.install(first);
  ASSERT_TRUE(r1.ok()) << r1.error();
  EXPECT_EQ(r1->slot, 'a');
  EXPECT_FALSE(r1->replaced);
  EXPECT_EQ(*store.load_active(), first);

  const Bytes second = route_bytes("second");
  auto r2 = store.install(second);
  ASSERT_TRUE(r2.ok()) << r2.error();
  EXPECT_EQ(r2->slot, 'b');
  ASSERT_TRUE(r2->replaced);
  EXPECT_EQ(*r2->replaced, r1->plan_hash);
  EXPECT_EQ(*store.load_active(), second);
  EXPECT_EQ(store.load_active_route()->route.site_name, "second");
  // The old route stays intact in the other slot until the next install.
  EXPECT_EQ(*read_file_bytes(dir_ / "slot_a.swr"), first);
  auto r3 = store.install(first);
  ASSERT_TRUE(r3.ok());
  EXPECT_EQ(r3->slot, 'a');
  EXPECT_FALSE(fs::exists(dir_ / "active.tmp"));
}

TEST_F(RouteStoreTest, RefusesDamagedRoutesAndKeepsTheActiveOne) {
  RouteStore store(dir_);
  const Bytes good = route_bytes("good");
  ASSERT_TRUE(store.install(good).ok());
  Bytes bad = route_bytes("bad");
  bad[bad.size() / 2] ^= 0x10;
  auto r = store.install(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("route refused"), std::string::npos);
  EXPECT_EQ(*store.load_active(), good);
  EXPECT_FALSE(fs::exists(dir_ / "slot_b.swr"));  // nothing was written
}

TEST_F(RouteStoreTest, TrustedKeyRefusesUnsignedAndForeignRoutes) {
  Ed25519Keypair ours = generate_keypair();
  Ed25519Keypair theirs = generate_keypair();
  RouteStore store(dir_, {ours.public_key});
  auto unsigned_route = store.install(route_bytes("plain"));
  ASSERT_FALSE(unsigned_route.ok());
  EXPECT_NE(unsigned_route.error().find("unsigned"), std::string::npos);
  auto foreign = store.install(route_bytes("foreign", {theirs.secret_key}));
  ASSERT_FALSE(foreign.ok());
  EXPECT_NE(foreign.error().find("does not verify"), std::string::npos);
  auto signed_route = store.install(route_bytes("signed", {ours.secret_key}));
  ASSERT_TRUE(signed_route.ok()) << signed_route.error();
  EXPECT_EQ(signed_route->signature, SignatureState::valid);
  EXPECT_TRUE(store.load_active().ok());
  // A slot swapped behind the store's back is refused at load time too.
  const Bytes plain = route_bytes("swapped");
  std::ofstream(dir_ / "slot_a.swr", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(plain.data()), static_cast<std::streamsize>(plain.size()));
  EXPECT_FALSE(store.load_active().ok());
  EXPECT_FALSE(RouteStore(dir_).load_active().ok());  // plan hash differs from the pointer's
}

// Someone with write access to the store but without the office key strips the signature of
// the active route and recomputes its CRCs: the plan hash still matches the pointer, so only the
// trusted keys refuse it. With two keys, a route signed by either loads.
TEST_F(RouteStoreTest, StrippedSignatureInTheSlotIsRefusedAtLoad) {
  const Ed25519Keypair office = generate_keypair();
  const Ed25519Keypair backup = generate_keypair();
  RouteStore store(dir_, {office.public_key, backup.public_key});
  ASSERT_TRUE(store.install(route_bytes("by backup", {backup.secret_key})).ok());
  ASSERT_TRUE(store.load_active().ok());
  const Bytes signed_route = route_bytes("by office", {office.secret_key});
  auto installed = store.install(signed_route);
  ASSERT_TRUE(installed.ok()) << installed.error();
  ASSERT_EQ(installed->slot, 'b');
  const Bytes stripped = swath::testing::strip_signature(signed_route);
  ASSERT_FALSE(write_route_file(dir_ / "slot_b.swr", stripped));
  EXPECT_TRUE(RouteStore(dir_).load_active().ok());  // an open store cannot tell
  auto refused = store.load_active_route();
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find("slot_b.swr: route is unsigned"), std::string::npos) << refused.error();
}

TEST_F(RouteStoreTest, DamagedPointerIsAnError) {
  RouteStore store(dir_);
  ASSERT_TRUE(store.install(route_bytes("x")).ok());
  for (const char* text : {"", "slot=c plan_hash=0000000000000000\n", "slot=a\n",
                           "slot=a plan_hash=12\n", "slot=a plan_hash=0000000000000000\nx"}) {
    std::ofstream(dir_ / "active", std::ios::trunc) << text;
    auto r = store.load_active();
    ASSERT_FALSE(r.ok()) << text;
  }
}

// A route flashed while a mission runs waits in pending.swr, verified like an install, and
// touches neither slot nor pointer until apply_pending(); a direct install drops it.
TEST_F(RouteStoreTest, PendingRouteWaitsThenInstallsOnce) {
  const Ed25519Keypair office = generate_keypair();
  RouteStore store(dir_, {office.public_key});
  const Bytes active = route_bytes("active", {office.secret_key});
  ASSERT_TRUE(store.install(active).ok());
  EXPECT_FALSE(store.pending());
  EXPECT_FALSE(store.apply_pending());

  auto unsigned_route = store.defer(route_bytes("plain"));
  ASSERT_FALSE(unsigned_route.ok());
  EXPECT_NE(unsigned_route.error().find("route is unsigned"), std::string::npos) << unsigned_route.error();
  EXPECT_FALSE(fs::exists(store.pending_path()));

  const Bytes next = route_bytes("next", {office.secret_key});
  auto deferred = store.defer(next);
  ASSERT_TRUE(deferred.ok()) << deferred.error();
  EXPECT_EQ(*store.load_active(), active);
  EXPECT_FALSE(fs::exists(dir_ / "slot_b.swr"));
  auto pending = store.pending();
  ASSERT_TRUE(pending && pending->ok());
  EXPECT_EQ((*pending)->route.site_name, "next");

  auto applied = store.apply_pending();
  ASSERT_TRUE(applied && applied->ok()) << (applied ? applied->error() : "none");
  EXPECT_EQ((*applied)->slot, 'b');
  EXPECT_EQ((*applied)->plan_hash, deferred->plan_hash);
  EXPECT_EQ(*store.load_active(), next);
  EXPECT_FALSE(fs::exists(store.pending_path()));
  EXPECT_FALSE(store.apply_pending());

  // A pending route older than a direct install never comes back.
  ASSERT_TRUE(store.defer(route_bytes("stale", {office.secret_key})).ok());
  ASSERT_TRUE(store.install(active).ok());
  EXPECT_FALSE(store.pending());
  EXPECT_EQ(*store.load_active(), active);

  // Keys changed since the route was deferred: it is removed, the active route stays.
  ASSERT_TRUE(store.defer(next).ok());
  RouteStore rekeyed(dir_, {generate_keypair().public_key});
  auto refused = rekeyed.apply_pending();
  ASSERT_TRUE(refused && !refused->ok());
  EXPECT_NE(refused->error().find("does not verify"), std::string::npos) << refused->error();
  EXPECT_FALSE(fs::exists(store.pending_path()));
  EXPECT_EQ(*store.load_active(), active);
}

// The lock is the kernel's: held while a descriptor is open, gone when the holder dies.
TEST_F(RouteStoreTest, StoreLockIsHeldUntilItsHolderExits) {
  auto free_lock = StoreLock::held_elsewhere(dir_);
  ASSERT_TRUE(free_lock.ok()) << free_lock.error();
  EXPECT_FALSE(*free_lock);
  int ready[2], release[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(release), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    auto lock = StoreLock::try_acquire(dir_);
    const char ok = lock.ok() && lock->has_value() ? 'y' : 'n';
    (void)!::write(ready[1], &ok, 1);
    char c;
    (void)!::read(release[0], &c, 1);  // until the parent closes its end... or kills us
    std::_Exit(0);
  }
  char ok = 0;
  ASSERT_EQ(::read(ready[0], &ok, 1), 1);
  ASSERT_EQ(ok, 'y');
  EXPECT_TRUE(*StoreLock::held_elsewhere(dir_));
  auto second = StoreLock::try_acquire(dir_);
  ASSERT_TRUE(second.ok());
  EXPECT_FALSE(second->has_value());
  auto waited = StoreLock::acquire(dir_, 100);
  ASSERT_FALSE(waited.ok());
  EXPECT_NE(waited.error().find("run.lock is held by another process"), std::string::npos) << waited.error();
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_FALSE(*StoreLock::held_elsewhere(dir_));
  auto mine = StoreLock::acquire(dir_, 100);
  EXPECT_TRUE(mine.ok());
  for (int fd : {ready[0], ready[1], release[0], release[1]}) ::close(fd);
}

// In-process crash at every numbered step (fork, die at step N): the active route afterwards
// is the old one before the pointer's rename, the new one after it.
TEST_F(RouteStoreTest, CrashAtEveryStepLeavesOldOrNew) {
  const Bytes old_route = route_bytes("old");
  const Bytes new_route = route_bytes("new");
  for (int step = 1; step <= 12; ++step) {
    fs::remove_all(dir_);
    ASSERT_TRUE(RouteStore(dir_).install(old_route).ok());
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      auto r = RouteStore(dir_).install(new_route, [step](int s) {
        if (s == step) _exit(42);
      });
      _exit(r.ok() ? 0 : 1);
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 42) << "step " << step << " was never reached";
    auto active = RouteStore(dir_).load_active();
    ASSERT_TRUE(active.ok()) << "step " << step << ": " << active.error();
    EXPECT_EQ(*active, step >= 11 ? new_route : old_route) << "step " << step;
    // The next install after the crash works.
    ASSERT_TRUE(RouteStore(dir_).install(new_route).ok());
    EXPECT_EQ(*RouteStore(dir_).load_active(), new_route);
  }
}

}  // namespace
}  // namespace swath::exec
