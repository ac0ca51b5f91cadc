// No heap allocation inside the Localizer after construction: global operator new is
// counted while a minute of receiver bytes and ticks (pre-built) is fed through it.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "executor/localization/localizer_test_sim.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// noinline: GCC otherwise pairs the inlined free() with a new-expression and warns.
[[gnu::noinline]] void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace swath::loc {
namespace {

using namespace sim;

TEST(Localizer, NoAllocationPerUpdate) {
  const LocalFrame frame(kOrigin);
  const LocalizerConfig lc;
  const double m_per_tick = 2 * M_PI * lc.wheel_radius_m / lc.ticks_per_rev;
  struct Event {
    double t_s;
    std::string bytes;  // empty: a tick sample
    std::int64_t left, right;
  };
  std::vector<Event> events;
  for (int k = 1; k <= 3000; ++k) {  // 60 s at 50 Hz, driving east at 0.4 m/s
    const double t = 0.02 * k;
    const double x = 0.4 * t;
    const auto ticks = static_cast<std::int64_t>(x / m_per_tick);
    events.push_back({t, {}, ticks, ticks});
    if (k % 5 == 0) {
      std::string bytes = gga(t, frame.to_geo(Point2{x - 0.3, 0.0}), 4);
      if (k % 50 == 0) bytes += gst(t, 0.015);
      if (k % 10 == 0) bytes += uniheading(t, 90.0, 0.17, 0.60);
      events.push_back({t, std::move(bytes), 0, 0});
    }
  }
  Localizer loc(lc, frame);
  const long before = g_allocations.load();
  for (const Event& e : events) {
    if (e.bytes.empty()) {
      loc.on_wheel_ticks(e.t_s, e.left, e.right);
    } else {
      loc.on_gnss_bytes(e.t_s, {reinterpret_cast<const std::uint8_t*>(e.bytes.data()),
                                e.bytes.size()});
    }
    EXPECT_TRUE(std::isfinite(loc.health().sigma_x_m));
  }
  const long allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_FALSE(loc.health().degraded);
  EXPECT_NEAR(loc.pose().x_m, 24.0, 0.05);
}

}  // namespace
}  // namespace swath::loc
