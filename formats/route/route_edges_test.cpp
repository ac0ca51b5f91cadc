// The edges section (id 8): boundary edge kinds travel with the route, and a reader that does
// not know the section refuses a route with a hard edge instead of driving it as soft.
#include <gtest/gtest.h>

#include "formats/route/route_codec.hpp"
#include "formats/route/route_test_util.hpp"

namespace swath {
namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr std::uint16_t kEdgesId = 8;
constexpr std::uint16_t kMustUnderstand = 1;

Bytes encode_ok(const Route& r) {
  auto b = encode_route(r);
  EXPECT_TRUE(b.ok()) << b.error();
  return b.ok() ? *b : Bytes{};
}

std::string decode_error(const Bytes& b) {
  auto d = decode_route(b);
  return d.ok() ? std::string("decoded") : d.error();
}

Route fenced_route() {
  Route r = testing::sample_route();  // four boundary edges
  r.boundary_edges = {EdgeKind::hard, EdgeKind::soft, EdgeKind::soft, EdgeKind::hard};
  return r;
}

TEST(RouteEdges, HardEdgesRoundTripInAMustUnderstandSection) {
  const Bytes b = encode_ok(fenced_route());
  auto d = decode_route(b);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->route.boundary_edges, fenced_route().boundary_edges);
  EXPECT_EQ(d->minor, 1);
  ASSERT_EQ(d->sections.size(), 8U);
  EXPECT_EQ(d->sections.back().name, "edges");
  testing::RouteParts p(b);
  EXPECT_EQ(p.get(kEdgesId).flags & kMustUnderstand, kMustUnderstand);
  // count 4, 3 runs: (1, hard) (2, soft) (1, hard)
  EXPECT_EQ(p.get(kEdgesId).payload, (Bytes{4, 3, 1, 1, 2, 0, 1, 1}));
  EXPECT_EQ(encode_ok(d->route), b);
}

TEST(RouteEdges, AllSoftRouteIsTheOneZeroRouteItWasBefore) {
  Route soft = testing::sample_route();
  const Bytes legacy = encode_ok(soft);
  soft.boundary_edges.assign(soft.boundary.size(), EdgeKind::soft);
  const Bytes b = encode_ok(soft);
  EXPECT_EQ(b, legacy);
  auto d = decode_route(b);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->minor, 0);
  EXPECT_TRUE(d->route.boundary_edges.empty());
  EXPECT_EQ(boundary_edge_kind(d->route, 2), EdgeKind::soft);
}

TEST(RouteEdges, KindsMustMatchTheBoundary) {
  Route r = fenced_route();
  r.boundary_edges.pop_back();
  auto e = encode_route(r);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().find("boundary_edges has 3 kinds for 4 boundary edges"), std::string::npos) << e.error();

  const Bytes b = encode_ok(fenced_route());
  testing::RouteParts short_count(b);
  short_count.get(kEdgesId).payload = {3, 2, 1, 1, 2, 0};
  EXPECT_NE(decode_error(short_count.build()).find("section 'edges': edge count 3 at byte"), std::string::npos)
      << decode_error(short_count.build());
  testing::RouteParts bad_kind(b);
  bad_kind.get(kEdgesId).payload = {4, 1, 4, 2};
  EXPECT_NE(decode_error(bad_kind.build()).find("edge run 0 has unknown kind 2"), std::string::npos);
  testing::RouteParts overlong(b);
  overlong.get(kEdgesId).payload = {4, 2, 3, 1, 2, 0};
  EXPECT_NE(decode_error(overlong.build()).find("edge run 1 at byte"), std::string::npos);
  testing::RouteParts uncovered(b);
  uncovered.get(kEdgesId).payload = {4, 1, 3, 1};
  EXPECT_NE(decode_error(uncovered.build()).find("edge runs cover 3 of 4 edges"), std::string::npos);
  testing::RouteParts bomb(b);
  bomb.get(kEdgesId).payload = {0xff, 0xff, 0xff, 0x0f, 1, 1, 1};
  EXPECT_NE(decode_error(bomb.build()).find("does not match the 4 boundary edges"), std::string::npos);
}

}  // namespace
}  // namespace swath
