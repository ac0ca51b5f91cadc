// The receiver on a real loopback socket, driven frame by frame: what it does with uploads that
// resume, break the protocol, arrive damaged, or come while the store is locked by a mission.
// (The whole `swath flash` -> `swath-exec receive` path, with real processes, is
// executor/cli/swath_flash_test.)
#include "executor/io/route_receiver/route_receiver.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <thread>

#include "executor/io/route_store/route_store.hpp"
#include "executor/io/route_store/store_lock.hpp"
#include "formats/route/route_test_util.hpp"

namespace swath::exec {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

Bytes route_bytes(const std::string& name, double length_m = 60.0) {
  Route r = swath::testing::boustrophedon_route(length_m, 0.1, 1.0, 1.0);
  r.site_name = name;
  return encode_route(r).value();
}

// Every file under the store (run.lock aside: it is the lock, not route state) and its bytes.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (!e.is_regular_file() || e.path().filename() == StoreLock::kFileName) continue;
    std::ifstream in(e.path(), std::ios::binary);
    files[fs::relative(e.path(), dir).string()] = std::string(std::istreambuf_iterator<char>(in), {});
  }
  return files;
}

class RouteReceiverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("route_receiver_test_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    store_ = dir_ / "store";
    auto l = flash::Listener::open({"127.0.0.1", 0});
    ASSERT_TRUE(l) << l.error();
    listener_.emplace(std::move(*l));
    server_ = std::thread([this] {
      RouteReceiver receiver({store_, {}, {}, 5000}, [this](const std::string& line) { log_.push_back(line); });
      for (;;) {
        auto c = listener_->accept(-1);
        if (!c || stop_) return;
        receiver.serve(*c);
      }
    });
    ASSERT_TRUE(RouteStore(store_).install(route_bytes("old")));
  }
  void TearDown() override {
    stop_ = true;
    (void)flash::Connection::connect({"127.0.0.1", listener_->port()}, 1000);  // wakes the accept
    server_.join();
    fs::remove_all(dir_);
  }
  flash::Connection connect() {
    auto c = flash::Connection::connect({"127.0.0.1", listener_->port()}, 2000);
    EXPECT_TRUE(c) << c.error();
    return std::move(*c);
  }
  static flash::Offer offer_of(const Bytes& b, bool at_dock = false) {
    return flash::Offer{flash::kProtocolVersion, at_dock, b.size(), flash::sha256(b)};
  }
  // Sends bytes [from, to) of `b` in protocol-sized chunks.
  static void send_range(flash::Connection& c, const Bytes& b, std::size_t from, std::size_t to) {
    for (std::size_t at = from; at < to; at += flash::kMaxChunkBytes) {
      const std::size_t n = std::min(flash::kMaxChunkBytes, to - at);
      ASSERT_FALSE(c.send(flash::Chunk{at, Bytes(b.begin() + static_cast<long>(at), b.begin() + static_cast<long>(at + n))}, 2000));
    }
  }
  static flash::Message reply(flash::Connection& c) {
    auto m = c.receive(5000);
    EXPECT_TRUE(m) << m.error();
    return m ? *m : flash::Message{flash::Refused{false, "no reply: " + m.error()}};
  }
  static std::string refusal(const flash::Message& m) {
    const auto* r = std::get_if<flash::Refused>(&m);
    return r ? r->text : "(not refused)";
  }

  fs::path dir_, store_;
  std::optional<flash::Listener> listener_;
  std::thread server_;
  std::atomic<bool> stop_{false};
  std::vector<std::string> log_;
};

TEST_F(RouteReceiverTest, BrokenUploadResumesAtTheRobotsOffsetAndInstalls) {
  const Bytes route = route_bytes("new", 2000.0);
  ASSERT_GT(route.size(), 3 * flash::kMaxChunkBytes / 2) << "the route must span several chunks";
  const auto before = snapshot(store_);
  const std::size_t half = route.size() / 2;
  {
    flash::Connection c = connect();
    ASSERT_FALSE(c.send(offer_of(route), 2000));
    const auto r = reply(c);
    ASSERT_TRUE(std::holds_alternative<flash::Resume>(r)) << refusal(r);
    EXPECT_EQ(std::get<flash::Resume>(r).offset, 0U);
    send_range(c, route, 0, half);
  }  // the link drops
  flash::Connection c = connect();
  ASSERT_FALSE(c.send(offer_of(route), 2000));
  const auto r = reply(c);
  ASSERT_TRUE(std::holds_alternative<flash::Resume>(r)) << refusal(r);
  EXPECT_EQ(std::get<flash::Resume>(r).offset, half);
  // Until the commit the old route is active and the slots are as they were.
  auto during = snapshot(store_);
  EXPECT_EQ(during.erase("incoming/" + flash::hex(flash::sha256(route)) + ".part"), 1U);
  EXPECT_EQ(during, before);
  send_range(c, route, half, route.size());
  ASSERT_FALSE(c.send(flash::Commit{}, 2000));
  const auto done = reply(c);
  ASSERT_TRUE(std::holds_alternative<flash::InstallResult>(done)) << refusal(done);
  const auto& result = std::get<flash::InstallResult>(done);
  EXPECT_EQ(result.outcome, flash::Outcome::installed);
  EXPECT_EQ(result.active_plan_hash, decode_route(route)->plan_hash);
  EXPECT_EQ(*RouteStore(store_).load_active(), route);
  EXPECT_TRUE(fs::is_empty(store_ / "incoming"));
}

TEST_F(RouteReceiverTest, ProtocolViolationsAreRefusedAndChangeNothing) {
  const Bytes route = route_bytes("new");
  const auto before = snapshot(store_);
  const auto session = [&](const std::function<void(flash::Connection&)>& steps) {
    flash::Connection c = connect();
    steps(c);
    return refusal(reply(c));
  };
  EXPECT_EQ(session([&](auto& c) { (void)c.send(flash::Chunk{0, {1, 2, 3}}, 2000); }),
            "bad request: a chunk before any offer");
  EXPECT_EQ(session([&](auto& c) { (void)c.send(flash::Commit{}, 2000); }), "bad request: a commit before any offer");
  EXPECT_EQ(session([&](auto& c) {
              (void)c.send(offer_of(route), 2000);
              (void)reply(c);
              (void)c.send(flash::Chunk{5, {1, 2, 3}}, 2000);
            }),
            "bad request: chunk at byte 5, expected byte 0");
  EXPECT_EQ(session([&](auto& c) {
              (void)c.send(offer_of(route), 2000);
              (void)reply(c);
              send_range(c, route, 0, 10);
              (void)c.send(flash::Commit{}, 2000);
            }),
            "bad request: commit at byte 10 of " + std::to_string(route.size()));
  EXPECT_EQ(session([&](auto& c) { (void)c.send(flash::Resume{0}, 2000); }),
            "bad request: a resume message comes from the robot, not to it");
  const std::string garbage = session([&](auto& c) {
    const char http[] = "GET / HTTP/1.1\r\n\r\n";
    (void)!::write(c.fd(), http, sizeof http - 1);
  });
  EXPECT_NE(garbage.find("bad request: not a swath flash frame"), std::string::npos) << garbage;
  auto after = snapshot(store_);
  std::erase_if(after, [](const auto& kv) { return kv.first.rfind("incoming/", 0) == 0; });
  EXPECT_EQ(after, before);
}

TEST_F(RouteReceiverTest, DamagedOrTruncatedUploadsAreRefused) {
  const Bytes route = route_bytes("new");
  const auto before = snapshot(store_);
  // The bytes do not match the offered hash: the client may send them again.
  {
    flash::Connection c = connect();
    ASSERT_FALSE(c.send(offer_of(route), 2000));
    (void)reply(c);
    Bytes flipped = route;
    flipped[route.size() / 2] ^= 0x40;
    send_range(c, flipped, 0, flipped.size());
    ASSERT_FALSE(c.send(flash::Commit{}, 2000));
    const auto r = reply(c);
    ASSERT_TRUE(std::holds_alternative<flash::Refused>(r));
    EXPECT_TRUE(std::get<flash::Refused>(r).retry);
    EXPECT_NE(refusal(r).find("upload damaged"), std::string::npos) << refusal(r);
  }
  // A truncated route file arrives intact (its hash matches): the route store refuses it.
  {
    Bytes truncated = route;
    truncated.resize(route.size() - 9);
    flash::Connection c = connect();
    ASSERT_FALSE(c.send(offer_of(truncated), 2000));
    (void)reply(c);
    send_range(c, truncated, 0, truncated.size());
    ASSERT_FALSE(c.send(flash::Commit{}, 2000));
    const auto r = reply(c);
    EXPECT_FALSE(std::get<flash::Refused>(r).retry);
    EXPECT_NE(refusal(r).find("route refused: "), std::string::npos) << refusal(r);
    EXPECT_NE(refusal(r).find("truncated"), std::string::npos) << refusal(r);
  }
  EXPECT_EQ(snapshot(store_), before);
}

TEST_F(RouteReceiverTest, WhileTheStoreIsLockedOnlyAnAtDockRouteIsKeptForLater) {
  const Bytes route = route_bytes("next");
  auto lock = StoreLock::try_acquire(store_);  // what a running `swath-exec run` holds
  ASSERT_TRUE(lock && lock->has_value());
  const auto before = snapshot(store_);
  {
    flash::Connection c = connect();
    ASSERT_FALSE(c.send(offer_of(route), 2000));
    const std::string text = refusal(reply(c));
    EXPECT_NE(text.find("a mission is running on this robot"), std::string::npos) << text;
    EXPECT_NE(text.find("--at-dock"), std::string::npos) << text;
  }
  EXPECT_EQ(snapshot(store_), before);
  flash::Connection c = connect();
  ASSERT_FALSE(c.send(offer_of(route, true), 2000));
  ASSERT_TRUE(std::holds_alternative<flash::Resume>(reply(c)));
  send_range(c, route, 0, route.size());
  ASSERT_FALSE(c.send(flash::Commit{}, 2000));
  const auto r = reply(c);
  ASSERT_TRUE(std::holds_alternative<flash::InstallResult>(r)) << refusal(r);
  const auto& result = std::get<flash::InstallResult>(r);
  EXPECT_EQ(result.outcome, flash::Outcome::deferred);
  EXPECT_EQ(result.route_plan_hash, decode_route(route)->plan_hash);
  EXPECT_EQ(result.active_plan_hash, RouteStore(store_).active_plan_hash());
  auto after = snapshot(store_);
  EXPECT_EQ(after.erase("pending.swr"), 1U);
  EXPECT_EQ(after, before);

  // With the mission over (lock released), an at-dock route is installed at once.
  lock->reset();
  flash::Connection idle = connect();
  ASSERT_FALSE(idle.send(offer_of(route, true), 2000));
  ASSERT_TRUE(std::holds_alternative<flash::Resume>(reply(idle)));
  send_range(idle, route, 0, route.size());
  ASSERT_FALSE(idle.send(flash::Commit{}, 2000));
  const auto now = reply(idle);
  ASSERT_TRUE(std::holds_alternative<flash::InstallResult>(now)) << refusal(now);
  EXPECT_EQ(std::get<flash::InstallResult>(now).outcome, flash::Outcome::installed);
  EXPECT_EQ(*RouteStore(store_).load_active(), route);
  EXPECT_FALSE(fs::exists(store_ / "pending.swr"));  // superseded by the install
}

TEST_F(RouteReceiverTest, StatusShowsTheMissionThePendingRouteAndBothSlots) {
  const Bytes route = route_bytes("next");
  auto lock = StoreLock::try_acquire(store_);
  ASSERT_TRUE(lock && lock->has_value());
  RouteStore store(store_);
  ASSERT_TRUE(store.defer(route));
  const PlanHash pending = decode_route(route)->plan_hash;
  const PlanHash active = store.active_plan_hash().value();
  RouteReceiver receiver({store_, {}, {}, 1000});
  const std::string status = receiver.status_text();
  EXPECT_NE(status.find("mission: running"), std::string::npos) << status;
  EXPECT_NE(status.find("pending: plan hash " + plan_hash_hex(pending)), std::string::npos) << status;
  EXPECT_NE(status.find("slot a: plan hash " + plan_hash_hex(active) + ", "), std::string::npos) << status;
  EXPECT_NE(status.find("[active]"), std::string::npos) << status;
  EXPECT_NE(status.find("slot b: empty"), std::string::npos) << status;
}

}  // namespace
}  // namespace swath::exec
