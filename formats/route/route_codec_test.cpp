#include "formats/route/route_codec.hpp"

#include <gtest/gtest.h>
#include <sodium.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "formats/route/crc32c.hpp"
#include "formats/route/route_test_util.hpp"

namespace swath {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes encode_ok(const Route& r, const EncodeOptions& o = {}) {
  auto e = encode_route(r, o);
  EXPECT_TRUE(e.ok()) << e.error();
  return e.ok() ? *e : Bytes{};
}

void set_u32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void set_u16(Bytes& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}

using Parts = testing::RouteParts;

void expect_route_near(const Route& a, const Route& b) {
  EXPECT_EQ(a.site_name, b.site_name);
  EXPECT_NEAR(a.origin.lat_deg, b.origin.lat_deg, 1e-9);
  EXPECT_NEAR(a.origin.lon_deg, b.origin.lon_deg, 1e-9);
  EXPECT_NEAR(a.origin.alt_m, b.origin.alt_m, 5e-4);
  EXPECT_NEAR(a.robot.working_width_m, b.robot.working_width_m, 5e-4);
  EXPECT_NEAR(a.robot.swath_spacing_m, b.robot.swath_spacing_m, 5e-4);
  EXPECT_NEAR(a.robot.footprint_radius_m, b.robot.footprint_radius_m, 5e-4);
  EXPECT_NEAR(a.robot.safety_margin_m, b.robot.safety_margin_m, 5e-4);
  EXPECT_NEAR(a.robot.nominal_speed_mps, b.robot.nominal_speed_mps, 5e-4);
  const auto rings_near = [](const Ring& x, const Ring& y) {
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_NEAR(x[i].x, y[i].x, 5e-4);
      EXPECT_NEAR(x[i].y, y[i].y, 5e-4);
    }
  };
  rings_near(a.boundary, b.boundary);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) rings_near(a.obstacles[i], b.obstacles[i]);
  ASSERT_EQ(a.admissible.size(), b.admissible.size());
  for (std::size_t i = 0; i < a.admissible.size(); ++i) {
    rings_near(a.admissible[i].outer, b.admissible[i].outer);
    ASSERT_EQ(a.admissible[i].holes.size(), b.admissible[i].holes.size());
    for (std::size_t h = 0; h < a.admissible[i].holes.size(); ++h) {
      rings_near(a.admissible[i].holes[h], b.admissible[i].holes[h]);
    }
  }
  for (const auto& [p, q] : {std::pair{a.dock, b.dock}, std::pair{a.staging, b.staging}}) {
    EXPECT_NEAR(p.x_m, q.x_m, 5e-4);
    EXPECT_NEAR(p.y_m, q.y_m, 5e-4);
    EXPECT_NEAR(p.yaw_rad, q.yaw_rad, 5e-5);
  }
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) {
    const Waypoint& x = a.waypoints[i];
    const Waypoint& y = b.waypoints[i];
    EXPECT_NEAR(x.p.x, y.p.x, 5e-4) << i;
    EXPECT_NEAR(x.p.y, y.p.y, 5e-4) << i;
    EXPECT_NEAR(x.yaw_rad, y.yaw_rad, 5e-5) << i;
    EXPECT_EQ(x.kind, y.kind) << i;
    EXPECT_EQ(x.tool_on, y.tool_on) << i;
    EXPECT_EQ(x.needs_routing, y.needs_routing) << i;
    EXPECT_EQ(x.swath_id, y.swath_id) << i;
  }
}

std::string decode_error(const Bytes& b, const DecodeOptions& o = {}) {
  auto d = decode_route(b, o);
  return d.ok() ? std::string("(decoded fine)") : d.error();
}

Ed25519Keypair fixed_keypair(std::uint8_t seed_byte) {
  EXPECT_GE(sodium_init(), 0);
  std::array<std::uint8_t, 32> seed{};
  seed.fill(seed_byte);
  Ed25519Keypair kp;
  crypto_sign_seed_keypair(kp.public_key.data(), kp.secret_key.data(), seed.data());
  return kp;
}

TEST(RouteCodec, RoundTripWithinQuantisationAndByteIdentical) {
  const Route r = testing::sample_route();
  const Bytes first = encode_ok(r);
  auto d = decode_route(first);
  ASSERT_TRUE(d.ok()) << d.error();
  expect_route_near(r, d->route);
  EXPECT_EQ(encode_ok(d->route), first);
  EXPECT_EQ(d->major, 1);
  EXPECT_EQ(d->minor, 0);
  EXPECT_EQ(d->signature, SignatureState::unsigned_route);
  EXPECT_EQ(d->file_bytes, first.size());
  ASSERT_EQ(d->sections.size(), 7U);
  EXPECT_EQ(d->sections[6].name, "waypoints");
  auto h = plan_hash(r);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(*h, d->plan_hash);
}

TEST(RouteCodec, EmptyRouteRoundTrips) {
  const Bytes b = encode_ok(Route{});
  auto d = decode_route(b);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_TRUE(d->route.waypoints.empty());
  EXPECT_EQ(encode_ok(d->route), b);
}

TEST(RouteCodec, PlanHashIdentifiesContentNotSignature) {
  const Route r = testing::sample_route();
  const auto kp = fixed_keypair(7);
  auto plain = decode_route(encode_ok(r));
  auto sig = decode_route(encode_ok(r, {kp.secret_key}));
  ASSERT_TRUE(plain.ok() && sig.ok());
  EXPECT_EQ(plain->plan_hash, sig->plan_hash);
  Route moved = r;
  moved.waypoints[10].p.x += 0.002;
  EXPECT_NE(*plan_hash(moved), plain->plan_hash);
  EXPECT_EQ(plan_hash_hex(0x0123456789abcdefULL), "0123456789abcdef");
}

TEST(RouteCodec, BoustrophedonMeetsTheThreeBytesPerWaypointGoal) {
  const Route r = testing::boustrophedon_route(10'000.0, 0.5, 50.0, 0.5);
  ASSERT_GT(r.waypoints.size(), 19'000U);
  const Bytes b = encode_ok(r);
  auto d = decode_route(b);
  ASSERT_TRUE(d.ok()) << d.error();
  const double bytes_per_wp =
      static_cast<double>(d->sections.back().bytes) / static_cast<double>(r.waypoints.size());
  EXPECT_LE(bytes_per_wp, 3.0);
  expect_route_near(r, d->route);
  EXPECT_EQ(encode_ok(d->route), b);
}

// Planners rotate swaths to the field: millimetre rounding then jitters every step by one unit,
// which the one-byte small-residual tokens absorb.
TEST(RouteCodec, RotatedBoustrophedonsStayWithinTheGoal) {
  for (const double deg : {1.0, 30.0, 47.3, 91.7, 180.0, 263.0}) {
    Route r = testing::boustrophedon_route(2'000.0, 0.5, 50.0, 0.9);
    testing::rotate_waypoints(r, deg * M_PI / 180.0, {12.3456, -7.891});
    const Bytes b = encode_ok(r);
    auto d = decode_route(b);
    ASSERT_TRUE(d.ok()) << d.error();
    const double bytes_per_wp =
        static_cast<double>(d->sections.back().bytes) / static_cast<double>(r.waypoints.size());
    EXPECT_LE(bytes_per_wp, 1.5) << deg << " deg";
    expect_route_near(r, d->route);
    EXPECT_EQ(encode_ok(d->route), b);
  }
}

TEST(RouteCodec, HeadingsAreStoredModuloAFullTurn) {
  Route r;
  r.waypoints.resize(4);
  r.waypoints[0].yaw_rad = 3 * M_PI / 2;
  r.waypoints[1].yaw_rad = -M_PI + 1e-6;  // both rounded ends of (-pi, pi] survive
  r.waypoints[2].yaw_rad = M_PI;
  r.waypoints[3].yaw_rad = -7.0;
  r.dock.yaw_rad = 2 * M_PI + 0.25;
  auto d = decode_route(encode_ok(r));
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_NEAR(d->route.waypoints[0].yaw_rad, -M_PI / 2, 2e-4);
  EXPECT_NEAR(d->route.waypoints[1].yaw_rad, -3.1416, 1e-9);
  EXPECT_NEAR(d->route.waypoints[2].yaw_rad, 3.1416, 1e-9);
  EXPECT_NEAR(d->route.waypoints[3].yaw_rad, -7.0 + 2 * M_PI, 2e-4);
  EXPECT_NEAR(d->route.dock.yaw_rad, 0.25, 2e-4);
}

TEST(RouteCodec, SignedRouteVerifiesOnlyWithTheRightKey) {
  const Route r = testing::sample_route();
  const auto kp = fixed_keypair(1);
  const auto other = fixed_keypair(2);
  const Bytes b = encode_ok(r, {kp.secret_key});
  auto unchecked = decode_route(b);
  ASSERT_TRUE(unchecked.ok()) << unchecked.error();
  EXPECT_EQ(unchecked->signature, SignatureState::not_checked);
  auto checked = decode_route(b, {{kp.public_key}});
  ASSERT_TRUE(checked.ok()) << checked.error();
  EXPECT_EQ(checked->signature, SignatureState::valid);
  EXPECT_NE(decode_error(b, {{other.public_key}}).find("does not verify"), std::string::npos);
  EXPECT_NE(decode_error(encode_ok(r), {{kp.public_key}}).find("unsigned"), std::string::npos);

  // Tampered content with every CRC recomputed: only the signature can tell.
  Parts p(Bytes(b.begin(), b.end() - 64));
  p.get(2).payload[0] ^= 1;
  Bytes forged = p.build();
  forged.insert(forged.end(), b.end() - 64, b.end());
  EXPECT_TRUE(decode_route(forged).ok());
  EXPECT_NE(decode_error(forged, {{kp.public_key}}).find("does not verify"), std::string::npos);
  // Signature bytes cut off.
  const Bytes cut(b.begin(), b.end() - 10);
  EXPECT_NE(decode_error(cut).find("signature missing"), std::string::npos);
}

TEST(RouteCodec, AnyOfSeveralTrustedKeysVerifies) {
  const auto office = fixed_keypair(1);
  const auto backup = fixed_keypair(2);
  const auto foreign = fixed_keypair(3);
  DecodeOptions both;
  both.trusted_keys = {office.public_key, backup.public_key};
  auto by_backup = decode_route(encode_ok(testing::sample_route(), {backup.secret_key}), both);
  ASSERT_TRUE(by_backup.ok()) << by_backup.error();
  EXPECT_EQ(by_backup->signature, SignatureState::valid);
  const Bytes by_foreign = encode_ok(testing::sample_route(), {foreign.secret_key});
  EXPECT_NE(decode_error(by_foreign, both).find("signature does not verify with any of the 2 trusted keys"),
            std::string::npos)
      << decode_error(by_foreign, both);
  // A signature stripped and the file CRC recomputed reads as unsigned, and is refused.
  const Bytes stripped = testing::strip_signature(encode_ok(testing::sample_route(), {office.secret_key}));
  auto open = decode_route(stripped);
  ASSERT_TRUE(open.ok()) << open.error();
  EXPECT_EQ(open->signature, SignatureState::unsigned_route);
  EXPECT_NE(decode_error(stripped, both).find("route is unsigned"), std::string::npos);
}

// 32 KB claiming 4 million waypoints (within no limit the options set, CRCs valid): the count
// is compared with what the bytes left can hold before the waypoints are allocated.
TEST(RouteCodec, WaypointCountMustFitTheBytesLeft) {
  const Bytes bomb = testing::waypoint_count_bomb(4'000'000, 32 * 1024);
  ASSERT_EQ(bomb.size(), 32U * 1024U);
  DecodeOptions no_limit;
  no_limit.max_waypoints = 100'000'000;
  const std::string e = decode_error(bomb, no_limit);
  EXPECT_EQ(e.rfind("section 'waypoints': waypoint count 4000000 at byte ", 0), 0U) << e;
  EXPECT_NE(e.find("cannot fit in the "), std::string::npos) << e;
  // The attribute runs' bytes hold no waypoints: one waypoint in one run and no token byte is
  // refused by the count, before the runs are read.
  Parts p(encode_ok(Route{}));
  p.get(7).payload = {0x01, 0x01, 0x01, 0x00, 0x00};  // 1 waypoint, 1 run of 1, no token byte
  EXPECT_NE(decode_error(p.build()).find("waypoint count 1 at byte"), std::string::npos)
      << decode_error(p.build());
  // As many as the bytes can hold decodes.
  Route straight;
  straight.waypoints.resize(63 * 40);
  for (std::size_t i = 0; i < straight.waypoints.size(); ++i) straight.waypoints[i].p = {0.5 * i, 0.0};
  auto d = decode_route(encode_ok(straight));
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->route.waypoints.size(), straight.waypoints.size());
}

TEST(RouteCodec, SiteNameIsUtf8WithoutControlCharacters) {
  Route r = testing::sample_route();
  r.site_name = "field\x1b[2J";
  auto e = encode_route(r);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error(), "site name 'field\\x1b[2J': control character U+001B at byte 5");
  r.site_name = "caf\xc3";
  ASSERT_FALSE(encode_route(r).ok());
  EXPECT_NE(encode_route(r).error().find("invalid UTF-8 at byte 3"), std::string::npos);

  const auto forged_name = [](std::string_view name) {
    Parts p(encode_ok(testing::sample_route()));
    Bytes& site = p.get(1).payload;
    const std::size_t old_length = site[0];  // the sample's name is shorter than 128 bytes
    site.erase(site.begin(), site.begin() + 1 + static_cast<std::ptrdiff_t>(old_length));
    site.insert(site.begin(), name.begin(), name.end());
    site.insert(site.begin(), static_cast<std::uint8_t>(name.size()));
    return p.build();
  };
  const std::string control = decode_error(forged_name("bad\x07name"));
  EXPECT_EQ(control.rfind("section 'site': site name at byte ", 0), 0U) << control;
  EXPECT_NE(control.find(": control character U+0007 at byte 3"), std::string::npos) << control;
  EXPECT_NE(decode_error(forged_name("x\xff")).find(": invalid UTF-8 at byte 1"), std::string::npos);
  EXPECT_TRUE(decode_route(forged_name("M\xc3\xbchlbach")).ok());
}

TEST(RouteCodec, EveryTruncationIsAnError) {
  const Bytes b = encode_ok(testing::sample_route(), {fixed_keypair(3).secret_key});
  for (std::size_t n = 0; n < b.size(); ++n) {
    const Bytes cut(b.begin(), b.begin() + n);
    auto d = decode_route(cut);
    ASSERT_FALSE(d.ok()) << n;
    EXPECT_FALSE(d.error().empty());
  }
  EXPECT_NE(decode_error(Bytes(b.begin(), b.begin() + 20)).find("truncated at byte 20"),
            std::string::npos);
}

TEST(RouteCodec, EveryBitFlipIsDetected) {
  const Bytes b = encode_ok(testing::sample_route());
  for (std::size_t i = 0; i < b.size(); ++i) {
    for (int bit = 0; bit < 8; bit += 3) {
      Bytes x = b;
      x[i] ^= static_cast<std::uint8_t>(1U << bit);
      auto d = decode_route(x);
      // Flipping the signed flag or a may-ignore bit is harmless to the content only if the
      // decoder still notices the length mismatch or a CRC; nothing may pass silently.
      EXPECT_FALSE(d.ok()) << "byte " << i << " bit " << bit;
    }
  }
}

TEST(RouteCodec, HeaderErrorsSayWhatIsWrong) {
  const Bytes b = encode_ok(testing::sample_route());
  EXPECT_NE(decode_error(Bytes{'P', 'K', 3, 4}).find("bad magic"), std::string::npos);
  EXPECT_NE(decode_error(Bytes{}).find("bad magic"), std::string::npos);

  Bytes newer = b;
  set_u16(newer, 8, 2);
  EXPECT_NE(decode_error(newer).find("newer major version 2"), std::string::npos);

  Parts p(b);
  set_u32(p.header, 12, 0x10);
  EXPECT_NE(decode_error(p.build()).find("unknown must-understand flag(s) 0x00000010"),
            std::string::npos);

  Parts minor(b);
  set_u16(minor.header, 10, 9);  // newer minor, unknown may-ignore bit: still readable
  set_u32(minor.header, 16, 0x80);
  auto d = decode_route(minor.build());
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->minor, 9);

  Bytes trailing = b;
  trailing.push_back(0);
  EXPECT_NE(decode_error(trailing).find("unexpected bytes"), std::string::npos);

  Bytes count = b;
  set_u32(count, 20, 0x0fffffff);
  EXPECT_NE(decode_error(count).find("section count 268435455 exceeds"), std::string::npos);

  Bytes crc = b;
  crc[crc.size() - 20] ^= 0x40;  // inside the waypoints section
  EXPECT_NE(decode_error(crc).find("bad CRC in section 6 ('waypoints'"), std::string::npos);
}

TEST(RouteCodec, UnknownSectionsAreSkippedUnlessMustUnderstand) {
  const Bytes b = encode_ok(testing::sample_route());
  Parts p(b);
  p.sections.push_back({99, 0, Bytes{1, 2, 3}});
  auto d = decode_route(p.build());
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->sections.back().name, "unknown");
  EXPECT_EQ(d->sections.back().bytes, 3U);
  p.sections.back().flags = 1;
  EXPECT_NE(decode_error(p.build()).find("unknown must-understand section"), std::string::npos);

  Parts dup(b);
  dup.sections.push_back(dup.sections[1]);
  EXPECT_NE(decode_error(dup.build()).find("duplicate"), std::string::npos);
  Parts missing(b);
  missing.sections.erase(missing.sections.begin() + 1);
  EXPECT_NE(decode_error(missing.build()).find("missing section 'robot'"), std::string::npos);
}

TEST(RouteCodec, ContentErrorsWithValidChecksums) {
  const Bytes b = encode_ok(testing::sample_route());
  {  // a count no remaining bytes can hold
    Parts p(b);
    p.get(3).payload = {0xff, 0xff, 0x03, 0x00};
    EXPECT_NE(decode_error(p.build()).find("boundary vertex count 65535 at byte"),
              std::string::npos);
  }
  {  // waypoint count beyond what the payload can justify
    Parts p(b);
    p.get(7).payload = {0xff, 0xff, 0xff, 0xff, 0x0f, 0x00};
    EXPECT_NE(decode_error(p.build()).find("waypoint count 4294967295"), std::string::npos);
  }
  {  // limit from the options
    DecodeOptions o;
    o.max_waypoints = 10;
    EXPECT_NE(decode_error(b, o).find("exceeds the limit of 10"), std::string::npos);
  }
  {  // truncated inside a section
    Parts p(b);
    p.get(6).payload.resize(2);
    EXPECT_NE(decode_error(p.build()).find("section 'poses': truncated at byte"),
              std::string::npos);
  }
  {  // extra bytes inside a section
    Parts p(b);
    p.get(2).payload.push_back(0);
    EXPECT_NE(decode_error(p.build()).find("section 'robot': 1 unused bytes"), std::string::npos);
  }
  {  // an overlong varint
    Parts p(b);
    p.get(2).payload = Bytes(11, 0x80);
    EXPECT_NE(decode_error(p.build()).find("varint"), std::string::npos);
  }
  {  // coordinates far beyond any site
    Parts p(b);
    p.get(3).payload = {0x01, 0xfe, 0xff, 0xff, 0xff, 0x7f, 0x00};
    EXPECT_NE(decode_error(p.build()).find("out of range"), std::string::npos);
  }
  {  // attribute runs that do not add up
    Route r;
    r.waypoints.resize(3);
    Parts p(encode_ok(r));
    Bytes& w = p.get(7).payload;  // count 3, 1 run: length 3, attr, swath id, token
    ASSERT_EQ(w[0], 3);
    ASSERT_EQ(w[2], 3);
    w[2] = 2;
    EXPECT_NE(decode_error(p.build()).find("attribute runs cover 2 of 3"), std::string::npos);
  }
}

TEST(RouteCodec, RandomGarbageNeverCrashes) {
  std::mt19937 rng(12345);
  const Bytes b = encode_ok(testing::sample_route());
  for (int trial = 0; trial < 2000; ++trial) {
    Parts p(b);
    auto& payload = p.sections[trial % p.sections.size()].payload;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !payload.empty(); ++e) {
      payload[rng() % payload.size()] = static_cast<std::uint8_t>(rng());
    }
    auto d = decode_route(p.build());  // must return, ok or not
    if (d.ok()) {
      // Whatever decodes survives encode -> decode -> encode byte-identically.
      const Bytes once = encode_ok(d->route);
      auto again = decode_route(once);
      ASSERT_TRUE(again.ok()) << again.error();
      EXPECT_EQ(encode_ok(again->route), once);
    }
  }
}

TEST(RouteCodec, EncoderRefusesWhatTheFormatCannotHold) {
  Route r = testing::sample_route();
  r.waypoints[3].p.x = std::nan("");
  auto e = encode_route(r);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().find("waypoint 3 x"), std::string::npos);
  r = testing::sample_route();
  r.robot.safety_margin_m = -1;
  EXPECT_FALSE(encode_route(r).ok());
  r = testing::sample_route();
  r.boundary[1].y = 2e6;
  EXPECT_FALSE(encode_route(r).ok());
}

TEST(RouteCodec, KeyFilesRoundTripAndRejectDamage) {
  const auto kp = generate_keypair();
  auto pk = parse_public_key(format_public_key(kp.public_key));
  auto sk = parse_secret_key(format_secret_key(kp.secret_key));
  ASSERT_TRUE(pk.ok() && sk.ok());
  EXPECT_EQ(*pk, kp.public_key);
  EXPECT_EQ(*sk, kp.secret_key);
  std::string damaged = format_secret_key(kp.secret_key);
  damaged[damaged.size() - 3] = damaged[damaged.size() - 3] == 'a' ? 'b' : 'a';
  EXPECT_FALSE(parse_secret_key(damaged).ok());
  EXPECT_FALSE(parse_public_key(format_secret_key(kp.secret_key)).ok());
  EXPECT_FALSE(parse_public_key("swath-ed25519-public zz").ok());
}

TEST(RouteCodec, FilesAreWrittenAtomicallyAndReadBack) {
  const auto dir = std::filesystem::temp_directory_path() / ("swr_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const Bytes b = encode_ok(testing::sample_route());
  ASSERT_FALSE(write_route_file(dir / "r.swr", b).has_value());
  EXPECT_FALSE(std::filesystem::exists(dir / "r.swr.tmp"));
  auto d = read_route_file(dir / "r.swr");
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->route.site_name, testing::sample_route().site_name);
  auto missing = read_route_file(dir / "nope.swr");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("nope.swr"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// The route fuzzer's seeds for the refusals a robot relies on (formats/route/fuzz_corpus): each
// is kept byte for byte and must be refused for its own reason. SWATH_REGENERATE_GOLDEN=1
// rewrites them.
TEST(RouteCodec, FuzzSeedsAreRefusedForTheirReason) {
  const std::filesystem::path dir = std::filesystem::path(SWATH_SOURCE_DIR) / "formats/route/fuzz_corpus/route_fuzz";
  const auto with_site_name = [](std::string_view name) {
    Parts p(encode_ok(testing::sample_route()));
    Bytes& site = p.get(1).payload;
    site.erase(site.begin(), site.begin() + 1 + site[0]);
    site.insert(site.begin(), name.begin(), name.end());
    site.insert(site.begin(), static_cast<std::uint8_t>(name.size()));
    return p.build();
  };
  Parts no_token(encode_ok(testing::sample_route()));
  no_token.get(7).payload = {0x01, 0x01, 0x01, 0x00, 0x00};
  struct Seed {
    const char* file;
    Bytes bytes;
    std::string reason;
    DecodeOptions options;
  };
  const Seed seeds[] = {
      {"waypoint_count_4m_in_32k.swr", testing::waypoint_count_bomb(4'000'000, 32 * 1024),
       "waypoint count 4000000 at byte", {}},
      {"waypoint_without_token.swr", no_token.build(), "waypoint count 1 at byte", {}},
      {"site_name_escape.swr", with_site_name("seq05\x1b[2J"), "control character U+001B at byte 5", {}},
      {"site_name_not_utf8.swr", with_site_name("seq05 \xc3("), "invalid UTF-8 at byte 6", {}},
      {"signature_stripped.swr", testing::strip_signature(encode_ok(testing::sample_route(), {fixed_keypair(42).secret_key})),
       "route is unsigned", {{fixed_keypair(42).public_key}}},
  };
  for (const Seed& seed : seeds) {
    if (std::getenv("SWATH_REGENERATE_GOLDEN")) {
      ASSERT_FALSE(write_route_file(dir / seed.file, seed.bytes).has_value());
    }
    auto stored = read_file_bytes(dir / seed.file);
    ASSERT_TRUE(stored.ok()) << stored.error();
    EXPECT_EQ(*stored, seed.bytes) << seed.file << " differs from what the test builds now";
    const std::string e = decode_error(*stored, seed.options);
    EXPECT_NE(e.find(seed.reason), std::string::npos) << seed.file << ": " << e;
  }
}

// Golden files pin the byte layout: a change that alters them is a format change (bump the
// version). SWATH_REGENERATE_GOLDEN=1 rewrites them after such a deliberate change.
TEST(RouteCodec, GoldenFiles) {
  const std::filesystem::path dir = std::filesystem::path(SWATH_SOURCE_DIR) / "formats/route/testdata";
  const auto kp = fixed_keypair(42);
  const std::pair<const char*, Bytes> goldens[] = {
      {"sample_v1_0.swr", encode_ok(testing::sample_route())},
      {"sample_v1_0_signed.swr", encode_ok(testing::sample_route(), {kp.secret_key})},
      {"boustrophedon_v1_0.swr", encode_ok(testing::boustrophedon_route(300.0, 0.5, 20.0, 0.9))},
  };
  for (const auto& [name, bytes] : goldens) {
    if (std::getenv("SWATH_REGENERATE_GOLDEN")) {
      ASSERT_FALSE(write_route_file(dir / name, bytes).has_value());
    }
    auto stored = read_file_bytes(dir / name);
    ASSERT_TRUE(stored.ok()) << stored.error();
    EXPECT_EQ(*stored, bytes) << name << " differs from what the encoder writes now";
    auto d = decode_route(*stored, {{kp.public_key}});
    if (std::string(name).find("signed") != std::string::npos) {
      ASSERT_TRUE(d.ok()) << d.error();
      EXPECT_EQ(d->signature, SignatureState::valid);
    }
    auto plain = decode_route(*stored);
    ASSERT_TRUE(plain.ok()) << plain.error();
    EXPECT_EQ(encode_ok(plain->route, d.ok() ? EncodeOptions{kp.secret_key} : EncodeOptions{}),
              *stored);
  }
  auto g = read_route_file(dir / "sample_v1_0.swr");
  ASSERT_TRUE(g.ok());
  expect_route_near(testing::sample_route(), g->route);
}

}  // namespace
}  // namespace swath
