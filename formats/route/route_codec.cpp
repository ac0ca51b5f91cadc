// The `.swr` codec. Layout and rationale: formats/README.md ("Route file byte layout").
#include "formats/route/route_codec.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

#include "formats/geo/text.hpp"
#include "formats/route/crc32c.hpp"

namespace swath {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'S', 'W', 'R', '\r', '\n', 0x1A, '\n'};
constexpr std::size_t kHeaderBytes = 32;
constexpr std::size_t kTableEntryBytes = 16;
constexpr std::size_t kFileCrcBytes = 4;
constexpr std::size_t kSignatureBytes = crypto_sign_BYTES;  // 64

constexpr std::uint32_t kMustUnderstandKnown = 0;     // no must-understand flag defined in 1.0
constexpr std::uint32_t kMayIgnoreSigned = 1U << 0;   // an Ed25519 signature follows the body
constexpr std::uint16_t kSectionMustUnderstand = 1U << 0;

enum SectionId : std::uint16_t {
  kSite = 1,
  kRobot = 2,
  kBoundary = 3,
  kObstacles = 4,
  kAdmissible = 5,
  kPoses = 6,
  kWaypoints = 7,
  kEdges = 8,  // minor 1; only written when some edge is hard, then MUST_UNDERSTAND
};
constexpr std::uint16_t kLastRequiredSection = kWaypoints;
constexpr std::uint16_t kLastKnownSection = kEdges;
// The minor version a file with the edges section carries; without it the file is 1.0.
constexpr std::uint16_t kMinorWithEdges = 1;

const char* section_name(std::uint16_t id) {
  switch (id) {
    case kSite: return "site";
    case kRobot: return "robot";
    case kBoundary: return "boundary";
    case kObstacles: return "obstacles";
    case kAdmissible: return "admissible";
    case kPoses: return "poses";
    case kWaypoints: return "waypoints";
    case kEdges: return "edges";
    default: return "unknown";
  }
}

constexpr std::int64_t kMaxCoordMm = 1'000'000'000;  // +-1000 km from the origin
// Headings are stored in 1e-4 rad modulo kYawTurnE4 in [-kMaxYawE4, kMaxYawE4]: both rounded
// ends of (-pi, pi] stay representable, so a heading decodes to the value it was given.
constexpr std::int64_t kMaxYawE4 = 31'416;
constexpr std::int64_t kYawTurnE4 = 2 * kMaxYawE4 + 1;
constexpr std::uint64_t kMaxParamMm = 1'000'000;     // 1 km (or 1 km/s): beyond any robot
constexpr std::int64_t kMaxAltMm = 100'000'000;      // +-100 km
// A waypoint token of one byte may stand for up to this many predicted waypoints, which is
// what lets the decoder bound the waypoint count by the payload size.
constexpr std::uint64_t kMaxPredictedRun = 63;
// One-byte tokens for residuals that are all in {-1, 0, 1}: what millimetre rounding leaves on
// a straight run at any angle.
constexpr std::uint64_t kSmallTokenFirst = 17;
constexpr std::uint64_t kSmallTokenCount = 27;  // index 13 (all zero) is not used
// An attribute run is at least a length varint, the attribute byte and a swath-id varint.
constexpr std::size_t kMinAttributeRunBytes = 3;

std::int64_t wrap_yaw_e4(std::int64_t v) {
  std::int64_t m = (v + kMaxYawE4) % kYawTurnE4;
  if (m < 0) m += kYawTurnE4;
  return m - kMaxYawE4;
}

// The heading a waypoint is expected to have: the previous one turned by the previous turn
// (straight runs and constant-rate arcs cost nothing).
std::int64_t predicted_yaw_e4(std::int64_t previous, std::int64_t before_previous) {
  return wrap_yaw_e4(previous + wrap_yaw_e4(previous - before_previous));
}

// ---------------------------------------------------------------------------------------
// Writing

struct Writer {
  std::vector<std::uint8_t> out;
  void u8(std::uint8_t v) { out.push_back(v); }
  void u16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void varint(std::uint64_t v) {
    while (v >= 0x80) {
      out.push_back(static_cast<std::uint8_t>(v | 0x80));
      v >>= 7;
    }
    out.push_back(static_cast<std::uint8_t>(v));
  }
  void svarint(std::int64_t v) {
    varint((static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63));
  }
  void bytes(std::span<const std::uint8_t> b) { out.insert(out.end(), b.begin(), b.end()); }
};

void put_u32_at(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// Quantises values, remembering the first one the format cannot hold.
struct Quantiser {
  std::string error;
  std::int64_t scaled(double value, double scale, std::int64_t limit, const std::string& what) {
    const double s = value * scale;
    if (!std::isfinite(s) || std::fabs(s) > static_cast<double>(limit)) {
      if (error.empty()) error = what + " = " + std::to_string(value) + " cannot be encoded";
      return 0;
    }
    return std::llround(s);
  }
  std::int64_t mm(double m, const std::string& what) { return scaled(m, 1000.0, kMaxCoordMm, what); }
  std::int64_t yaw(double rad, const std::string& what) {
    return wrap_yaw_e4(scaled(rad, 1e4, 1'000'000'000, what));
  }
  std::uint64_t param_mm(double m, const std::string& what) {
    if (!(m >= 0.0)) {
      if (error.empty()) error = what + " = " + std::to_string(m) + " must be >= 0";
      return 0;
    }
    return static_cast<std::uint64_t>(scaled(m, 1000.0, kMaxParamMm, what));
  }
};

void put_ring(Writer& w, Quantiser& q, const Ring& ring, const std::string& what) {
  w.varint(ring.size());
  std::int64_t px = 0;
  std::int64_t py = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const std::int64_t x = q.mm(ring[i].x, what + " vertex " + std::to_string(i) + " x");
    const std::int64_t y = q.mm(ring[i].y, what + " vertex " + std::to_string(i) + " y");
    w.svarint(x - px);
    w.svarint(y - py);
    px = x;
    py = y;
  }
}

void put_pose(Writer& w, Quantiser& q, const Pose2& pose, const std::string& what) {
  w.svarint(q.mm(pose.x_m, what + " x_m"));
  w.svarint(q.mm(pose.y_m, what + " y_m"));
  w.svarint(q.yaw(pose.yaw_rad, what + " yaw_rad"));
}

std::uint8_t attribute_byte(const Waypoint& w) {
  return static_cast<std::uint8_t>(static_cast<unsigned>(w.kind) | (w.tool_on ? 4U : 0U) |
                                   (w.needs_routing ? 8U : 0U));
}

void put_waypoints(Writer& w, Quantiser& q, const std::vector<Waypoint>& wps) {
  w.varint(wps.size());
  // Attribute runs.
  std::vector<std::pair<std::size_t, std::size_t>> runs;  // (first index, length)
  for (std::size_t i = 0; i < wps.size(); ++i) {
    if (!runs.empty()) {
      const Waypoint& a = wps[runs.back().first];
      if (attribute_byte(a) == attribute_byte(wps[i]) && a.swath_id == wps[i].swath_id) {
        ++runs.back().second;
        continue;
      }
    }
    runs.emplace_back(i, 1);
  }
  w.varint(runs.size());
  for (const auto& [first, length] : runs) {
    w.varint(length);
    w.u8(attribute_byte(wps[first]));
    w.varint(wps[first].swath_id);
  }
  // Positions and headings as residuals against a constant-velocity prediction.
  std::int64_t px = 0, py = 0, dx = 0, dy = 0, pyaw = 0, ppyaw = 0;
  std::uint64_t pending = 0;  // predicted waypoints not yet written
  auto flush = [&] {
    while (pending > 0) {
      const std::uint64_t k = std::min(pending, kMaxPredictedRun);
      w.varint(k << 1);
      pending -= k;
    }
  };
  for (std::size_t i = 0; i < wps.size(); ++i) {
    const std::string what = "waypoint " + std::to_string(i);
    const std::int64_t x = q.mm(wps[i].p.x, what + " x");
    const std::int64_t y = q.mm(wps[i].p.y, what + " y");
    const std::int64_t yaw = q.yaw(wps[i].yaw_rad, what + " yaw_rad");
    const std::int64_t rx = x - (px + dx);
    const std::int64_t ry = y - (py + dy);
    const std::int64_t ryaw = wrap_yaw_e4(yaw - predicted_yaw_e4(pyaw, ppyaw));
    if (rx == 0 && ry == 0 && ryaw == 0) {
      ++pending;
    } else if (std::llabs(rx) <= 1 && std::llabs(ry) <= 1 && std::llabs(ryaw) <= 1) {
      flush();
      w.varint(kSmallTokenFirst + 2 * static_cast<std::uint64_t>((rx + 1) * 9 + (ry + 1) * 3 + ryaw + 1));
    } else {
      flush();
      const unsigned mask = (rx != 0 ? 1U : 0U) | (ry != 0 ? 2U : 0U) | (ryaw != 0 ? 4U : 0U);
      w.varint(1U | (mask << 1));
      if (rx != 0) w.svarint(rx);
      if (ry != 0) w.svarint(ry);
      if (ryaw != 0) w.svarint(ryaw);
    }
    dx = x - px;
    dy = y - py;
    px = x;
    py = y;
    ppyaw = pyaw;
    pyaw = yaw;
  }
  flush();
}

// The edges section: the kind of each boundary edge as runs. Written only when some edge is
// hard: a route with every edge soft is a 1.0 route, read the same by every reader.
bool has_hard_edge(const Route& route) {
  return std::find(route.boundary_edges.begin(), route.boundary_edges.end(), EdgeKind::hard) !=
         route.boundary_edges.end();
}

std::optional<std::string> edges_problem(const Route& route) {
  if (route.boundary_edges.empty() || route.boundary_edges.size() == route.boundary.size()) {
    return std::nullopt;
  }
  return "boundary_edges has " + std::to_string(route.boundary_edges.size()) + " kinds for " +
         std::to_string(route.boundary.size()) + " boundary edges";
}

void put_boundary_edges(Writer& w, const std::vector<EdgeKind>& kinds) {
  w.varint(kinds.size());
  std::vector<std::pair<std::size_t, EdgeKind>> runs;  // (length, kind)
  for (const EdgeKind k : kinds) {
    if (!runs.empty() && runs.back().second == k) {
      ++runs.back().first;
    } else {
      runs.emplace_back(1, k);
    }
  }
  w.varint(runs.size());
  for (const auto& [length, kind] : runs) {
    w.varint(length);
    w.u8(static_cast<std::uint8_t>(kind));
  }
}

// ---------------------------------------------------------------------------------------
// Reading

class Reader {
 public:
  Reader(std::span<const std::uint8_t> all, std::size_t begin, std::size_t end, std::string where)
      : all_(all), pos_(begin), end_(end), where_(std::move(where)) {}

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return end_ - pos_; }
  bool at_end() const { return pos_ == end_; }

  void fail(const std::string& what) {
    if (error_.empty()) error_ = where_ + ": " + what;
  }
  void fail_at(const std::string& what) { fail(what + " at byte " + std::to_string(pos_)); }

  std::uint64_t fixed(int n) {
    if (!ok()) return 0;
    if (remaining() < static_cast<std::size_t>(n)) {
      fail("truncated at byte " + std::to_string(end_) + " (need " + std::to_string(n) +
           " bytes at byte " + std::to_string(pos_) + ")");
      return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(all_[pos_ + i]) << (8 * i);
    pos_ += n;
    return v;
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(fixed(1)); }

  std::uint64_t varint() {
    if (!ok()) return 0;
    std::uint64_t v = 0;
    const std::size_t start = pos_;
    for (int shift = 0; shift < 64; shift += 7) {
      if (pos_ >= end_) {
        fail("truncated at byte " + std::to_string(end_) + " (varint starting at byte " +
             std::to_string(start) + ")");
        return 0;
      }
      const std::uint8_t b = all_[pos_++];
      if (shift == 63 && (b & 0xFE) != 0) {
        fail("varint at byte " + std::to_string(start) + " overflows 64 bits");
        return 0;
      }
      v |= static_cast<std::uint64_t>(b & 0x7F) << shift;
      if ((b & 0x80) == 0) {
        if (b == 0 && shift > 0) {
          fail("non-minimal varint at byte " + std::to_string(start));
          return 0;
        }
        return v;
      }
    }
    fail("varint at byte " + std::to_string(start) + " is longer than 10 bytes");
    return 0;
  }
  std::int64_t svarint() {
    const std::uint64_t u = varint();
    return static_cast<std::int64_t>((u >> 1) ^ (~(u & 1) + 1));
  }
  // A signed value that must lie in [-limit, limit].
  std::int64_t bounded(std::int64_t limit, const std::string& what) {
    const std::size_t at = pos_;
    const std::int64_t v = svarint();
    if (ok() && (v > limit || v < -limit)) {
      fail(what + " " + std::to_string(v) + " out of range at byte " + std::to_string(at));
      return 0;
    }
    return v;
  }
  // A count of items each needing at least `min_bytes` bytes: refused if the rest of the
  // section cannot hold them, so no length field makes us allocate more than the input.
  std::size_t count(std::size_t min_bytes, const std::string& what) {
    const std::size_t at = pos_;
    const std::uint64_t n = varint();
    if (ok() && n > remaining() / min_bytes) {
      fail(what + " count " + std::to_string(n) + " at byte " + std::to_string(at) +
           " exceeds the " + std::to_string(remaining()) + " remaining bytes");
      return 0;
    }
    return static_cast<std::size_t>(n);
  }
  std::span<const std::uint8_t> take(std::size_t n) {
    if (!ok()) return {};
    if (remaining() < n) {
      fail("truncated at byte " + std::to_string(end_) + " (need " + std::to_string(n) +
           " bytes at byte " + std::to_string(pos_) + ")");
      return {};
    }
    auto s = all_.subspan(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  std::span<const std::uint8_t> all_;
  std::size_t pos_;
  std::size_t end_;
  std::string where_;
  std::string error_;
};

Ring read_ring(Reader& r, const std::string& what) {
  Ring ring;
  const std::size_t n = r.count(2, what + " vertex");
  ring.reserve(n);
  std::int64_t x = 0;
  std::int64_t y = 0;
  for (std::size_t i = 0; i < n && r.ok(); ++i) {
    x += r.bounded(2 * kMaxCoordMm, what + " delta x");
    y += r.bounded(2 * kMaxCoordMm, what + " delta y");
    if (r.ok() && (std::llabs(x) > kMaxCoordMm || std::llabs(y) > kMaxCoordMm)) {
      r.fail_at(what + " vertex " + std::to_string(i) + " lies beyond 1000 km");
    }
    ring.push_back({static_cast<double>(x) / 1000.0, static_cast<double>(y) / 1000.0});
  }
  return ring;
}

Pose2 read_pose(Reader& r, const std::string& what) {
  Pose2 p;
  p.x_m = static_cast<double>(r.bounded(kMaxCoordMm, what + " x")) / 1000.0;
  p.y_m = static_cast<double>(r.bounded(kMaxCoordMm, what + " y")) / 1000.0;
  p.yaw_rad = static_cast<double>(r.bounded(kMaxYawE4, what + " yaw")) * 1e-4;
  return p;
}

void read_site(Reader& r, Route& route) {
  const std::size_t n = r.count(1, "site name byte");
  const std::size_t name_at = r.pos();
  const auto name = r.take(n);
  route.site_name.assign(name.begin(), name.end());
  if (const auto problem = text_problem(route.site_name); r.ok() && problem) {
    r.fail("site name at byte " + std::to_string(name_at) + ": " + *problem);
    return;
  }
  const auto lat = static_cast<std::int64_t>(r.fixed(8));
  const auto lon = static_cast<std::int64_t>(r.fixed(8));
  const auto alt = static_cast<std::int32_t>(static_cast<std::uint32_t>(r.fixed(4)));
  if (!r.ok()) return;
  if (lat > 90'000'000'000LL || lat < -90'000'000'000LL) r.fail("origin latitude out of range");
  if (lon > 180'000'000'000LL || lon < -180'000'000'000LL) {
    r.fail("origin longitude out of range");
  }
  if (alt > kMaxAltMm || alt < -kMaxAltMm) r.fail("origin altitude out of range");
  route.origin = {static_cast<double>(lat) * 1e-9, static_cast<double>(lon) * 1e-9,
                  static_cast<double>(alt) / 1000.0};
}

// Runs of (length >= 1, kind 0 soft / 1 hard) covering the edge count exactly. Read after the
// boundary: the count must equal its vertex count, which bounds what is allocated.
void read_boundary_edges(Reader& r, Route& route) {
  const std::size_t at = r.pos();
  const std::uint64_t n = r.varint();
  if (r.ok() && n != route.boundary.size()) {
    r.fail("edge count " + std::to_string(n) + " at byte " + std::to_string(at) + " does not match the " +
           std::to_string(route.boundary.size()) + " boundary edges");
    return;
  }
  const std::size_t runs = r.count(2, "edge run");
  route.boundary_edges.reserve(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < runs && r.ok(); ++k) {
    const std::size_t run_at = r.pos();
    const std::uint64_t length = r.varint();
    const std::uint8_t kind = r.u8();
    if (!r.ok()) return;
    if (length == 0 || length > n - route.boundary_edges.size()) {
      r.fail("edge run " + std::to_string(k) + " at byte " + std::to_string(run_at) + " has length " +
             std::to_string(length) + " but " + std::to_string(n - route.boundary_edges.size()) +
             " edges are left");
      return;
    }
    if (kind > static_cast<std::uint8_t>(EdgeKind::hard)) {
      r.fail("edge run " + std::to_string(k) + " has unknown kind " + std::to_string(kind));
      return;
    }
    route.boundary_edges.insert(route.boundary_edges.end(), length, static_cast<EdgeKind>(kind));
  }
  if (r.ok() && route.boundary_edges.size() != n) {
    r.fail("edge runs cover " + std::to_string(route.boundary_edges.size()) + " of " + std::to_string(n) +
           " edges");
  }
}

void read_robot(Reader& r, Route& route) {
  double* fields[] = {&route.robot.working_width_m, &route.robot.swath_spacing_m,
                      &route.robot.footprint_radius_m, &route.robot.safety_margin_m,
                      &route.robot.nominal_speed_mps};
  for (double* f : fields) {
    const std::uint64_t v = r.varint();
    if (r.ok() && v > kMaxParamMm) r.fail_at("robot parameter " + std::to_string(v) + " too large");
    *f = static_cast<double>(v) / 1000.0;
  }
}

// The attribute runs, applied to `wps`; they must cover every waypoint exactly.
void read_attribute_runs(Reader& r, std::size_t runs, std::vector<Waypoint>& wps) {
  const std::size_t n = wps.size();
  std::size_t filled = 0;
  for (std::size_t k = 0; k < runs && r.ok(); ++k) {
    const std::size_t run_at = r.pos();
    const std::uint64_t length = r.varint();
    const std::uint8_t attr = r.u8();
    const std::uint64_t swath_id = r.varint();
    if (!r.ok()) return;
    if (length == 0 || length > n - filled) {
      r.fail("attribute run " + std::to_string(k) + " at byte " + std::to_string(run_at) +
             " has length " + std::to_string(length) + " but " + std::to_string(n - filled) +
             " waypoints are left");
      return;
    }
    if ((attr & 0xF0) != 0) {
      r.fail("attribute run " + std::to_string(k) + " has unknown attribute bits 0x" +
             std::to_string(attr));
      return;
    }
    if (swath_id > std::numeric_limits<std::uint32_t>::max()) {
      r.fail("attribute run " + std::to_string(k) + " swath id exceeds 32 bits");
      return;
    }
    for (std::uint64_t j = 0; j < length; ++j) {
      Waypoint& w = wps[filled++];
      w.kind = static_cast<SegmentKind>(attr & 3);
      w.tool_on = (attr & 4) != 0;
      w.needs_routing = (attr & 8) != 0;
      w.swath_id = static_cast<std::uint32_t>(swath_id);
    }
  }
  if (r.ok() && filled != n) {
    r.fail("attribute runs cover " + std::to_string(filled) + " of " + std::to_string(n) +
           " waypoints");
  }
}

// The residuals of one waypoint token: how many waypoints it stands for and their residuals.
struct WaypointToken {
  std::uint64_t repeat = 1;
  std::int64_t rx = 0, ry = 0, ryaw = 0;
};

WaypointToken read_waypoint_token(Reader& r, std::uint64_t waypoints_left) {
  WaypointToken t;
  const std::size_t token_at = r.pos();
  const std::uint64_t token = r.varint();
  if (!r.ok()) return t;
  if ((token & 1) == 0) {
    t.repeat = token >> 1;
    if (t.repeat == 0 || t.repeat > kMaxPredictedRun || t.repeat > waypoints_left) {
      r.fail("waypoint run of " + std::to_string(t.repeat) + " at byte " +
             std::to_string(token_at) + " is invalid (" + std::to_string(waypoints_left) +
             " waypoints left, at most " + std::to_string(kMaxPredictedRun) + " per run)");
    }
    return t;
  }
  if (token >= kSmallTokenFirst) {
    const std::uint64_t index = (token - kSmallTokenFirst) / 2;
    if (index >= kSmallTokenCount || index == 13) {
      r.fail("waypoint token " + std::to_string(token) + " at byte " +
             std::to_string(token_at) + " is invalid");
      return t;
    }
    t.rx = static_cast<std::int64_t>(index / 9) - 1;
    t.ry = static_cast<std::int64_t>(index / 3 % 3) - 1;
    t.ryaw = static_cast<std::int64_t>(index % 3) - 1;
    return t;
  }
  const std::uint64_t mask = token >> 1;
  if (mask == 0 || mask > 7) {
    r.fail("waypoint token " + std::to_string(token) + " at byte " + std::to_string(token_at) +
           " is invalid");
    return t;
  }
  const auto residual = [&](std::int64_t limit, const char* what) {
    const std::size_t res_at = r.pos();
    const std::int64_t v = r.bounded(limit, std::string("waypoint ") + what + " residual");
    if (r.ok() && v == 0) r.fail("zero residual written at byte " + std::to_string(res_at));
    return v;
  };
  if (mask & 1) t.rx = residual(4 * kMaxCoordMm, "x");
  if (mask & 2) t.ry = residual(4 * kMaxCoordMm, "y");
  if (mask & 4) t.ryaw = residual(kMaxYawE4, "yaw");
  return t;
}

// Positions and headings from the tokens: each residual added to the constant-velocity and
// constant-turn-rate prediction.
void read_waypoint_tokens(Reader& r, std::vector<Waypoint>& wps) {
  const std::size_t n = wps.size();
  std::int64_t px = 0, py = 0, dx = 0, dy = 0, pyaw = 0, ppyaw = 0;
  std::size_t i = 0;
  while (i < n && r.ok()) {
    const std::size_t token_at = r.pos();
    const WaypointToken t = read_waypoint_token(r, n - i);
    if (!r.ok()) return;
    for (std::uint64_t j = 0; j < t.repeat; ++j, ++i) {
      const std::int64_t x = px + dx + t.rx;
      const std::int64_t y = py + dy + t.ry;
      if (std::llabs(x) > kMaxCoordMm || std::llabs(y) > kMaxCoordMm) {
        r.fail("waypoint " + std::to_string(i) + " lies beyond 1000 km (token at byte " +
               std::to_string(token_at) + ")");
        return;
      }
      const std::int64_t yaw = wrap_yaw_e4(predicted_yaw_e4(pyaw, ppyaw) + t.ryaw);
      wps[i].p = {static_cast<double>(x) / 1000.0, static_cast<double>(y) / 1000.0};
      wps[i].yaw_rad = static_cast<double>(yaw) * 1e-4;
      dx = x - px;
      dy = y - py;
      px = x;
      py = y;
      ppyaw = pyaw;
      pyaw = yaw;
    }
  }
}

// Waypoint count N, run count R, R attribute runs, then tokens. Both counts are checked against
// the bytes left before anything is allocated: a run takes at least 3 bytes and a token byte
// stands for at most kMaxPredictedRun waypoints.
void read_waypoints(Reader& r, Route& route, const DecodeOptions& options) {
  const std::size_t at = r.pos();
  const std::uint64_t n = r.varint();
  const std::size_t runs = r.count(kMinAttributeRunBytes, "attribute run");
  if (!r.ok()) return;
  const std::size_t token_bytes = r.remaining() - runs * kMinAttributeRunBytes;
  if (n > kMaxPredictedRun * token_bytes) {
    r.fail("waypoint count " + std::to_string(n) + " at byte " + std::to_string(at) +
           " cannot fit in the " + std::to_string(r.remaining()) + " bytes left: " +
           std::to_string(runs) + " attribute run(s) and at most " +
           std::to_string(kMaxPredictedRun) + " waypoints per token byte hold at most " +
           std::to_string(kMaxPredictedRun * token_bytes));
    return;
  }
  if (n > options.max_waypoints) {
    r.fail("waypoint count " + std::to_string(n) + " exceeds the limit of " +
           std::to_string(options.max_waypoints));
    return;
  }
  route.waypoints.resize(static_cast<std::size_t>(n));
  read_attribute_runs(r, runs, route.waypoints);
  read_waypoint_tokens(r, route.waypoints);
}

std::uint32_t read_u32(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) |
         (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
std::uint16_t read_u16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

bool init_sodium() { return sodium_init() >= 0; }

bool signed_by_any(std::span<const std::uint8_t> body, std::span<const std::uint8_t> signature,
                   const std::vector<Ed25519PublicKey>& keys) {
  for (const Ed25519PublicKey& key : keys) {
    if (crypto_sign_verify_detached(signature.data(), body.data(), body.size(), key.data()) == 0) {
      return true;
    }
  }
  return false;
}

class PlanHasher {
 public:
  PlanHasher() { crypto_generichash_init(&state_, nullptr, 0, 16); }
  void add_section(std::uint16_t id, std::span<const std::uint8_t> payload) {
    std::uint8_t head[6];
    head[0] = static_cast<std::uint8_t>(id);
    head[1] = static_cast<std::uint8_t>(id >> 8);
    const auto len = static_cast<std::uint32_t>(payload.size());
    for (int i = 0; i < 4; ++i) head[2 + i] = static_cast<std::uint8_t>(len >> (8 * i));
    crypto_generichash_update(&state_, head, sizeof head);
    crypto_generichash_update(&state_, payload.data(), payload.size());
  }
  PlanHash finish() {
    std::uint8_t out[16];
    crypto_generichash_final(&state_, out, sizeof out);
    PlanHash h = 0;
    for (int i = 0; i < 8; ++i) h |= static_cast<PlanHash>(out[i]) << (8 * i);
    return h;
  }

 private:
  crypto_generichash_state state_{};
};

struct Encoded {
  std::vector<std::uint8_t> bytes;
  PlanHash hash = 0;
};

Result<Encoded> encode(const Route& route, const EncodeOptions& options) {
  if (!init_sodium()) return make_error("libsodium failed to initialise");
  if (const auto problem = text_problem(route.site_name)) {
    return make_error("site name '" + escaped_text(route.site_name) + "': " + *problem);
  }
  Quantiser q;
  std::vector<std::pair<std::uint16_t, std::vector<std::uint8_t>>> sections;
  {
    Writer w;
    w.varint(route.site_name.size());
    w.bytes({reinterpret_cast<const std::uint8_t*>(route.site_name.data()),
             route.site_name.size()});
    w.u64(static_cast<std::uint64_t>(q.scaled(route.origin.lat_deg, 1e9, 90'000'000'000LL,
                                              "origin lat_deg")));
    w.u64(static_cast<std::uint64_t>(q.scaled(route.origin.lon_deg, 1e9, 180'000'000'000LL,
                                              "origin lon_deg")));
    w.u32(static_cast<std::uint32_t>(
        static_cast<std::int32_t>(q.scaled(route.origin.alt_m, 1000.0, kMaxAltMm, "origin alt_m"))));
    sections.emplace_back(kSite, std::move(w.out));
  }
  {
    Writer w;
    const RobotParams& p = route.robot;
    w.varint(q.param_mm(p.working_width_m, "robot working_width_m"));
    w.varint(q.param_mm(p.swath_spacing_m, "robot swath_spacing_m"));
    w.varint(q.param_mm(p.footprint_radius_m, "robot footprint_radius_m"));
    w.varint(q.param_mm(p.safety_margin_m, "robot safety_margin_m"));
    w.varint(q.param_mm(p.nominal_speed_mps, "robot nominal_speed_mps"));
    sections.emplace_back(kRobot, std::move(w.out));
  }
  {
    Writer w;
    put_ring(w, q, route.boundary, "boundary");
    sections.emplace_back(kBoundary, std::move(w.out));
  }
  {
    Writer w;
    w.varint(route.obstacles.size());
    for (std::size_t i = 0; i < route.obstacles.size(); ++i) {
      put_ring(w, q, route.obstacles[i], "obstacle " + std::to_string(i));
    }
    sections.emplace_back(kObstacles, std::move(w.out));
  }
  {
    Writer w;
    w.varint(route.admissible.size());
    for (std::size_t i = 0; i < route.admissible.size(); ++i) {
      const PolygonWithHoles& poly = route.admissible[i];
      const std::string what = "admissible polygon " + std::to_string(i);
      put_ring(w, q, poly.outer, what + " outer");
      w.varint(poly.holes.size());
      for (std::size_t h = 0; h < poly.holes.size(); ++h) {
        put_ring(w, q, poly.holes[h], what + " hole " + std::to_string(h));
      }
    }
    sections.emplace_back(kAdmissible, std::move(w.out));
  }
  {
    Writer w;
    put_pose(w, q, route.dock, "dock");
    put_pose(w, q, route.staging, "staging");
    sections.emplace_back(kPoses, std::move(w.out));
  }
  {
    Writer w;
    put_waypoints(w, q, route.waypoints);
    sections.emplace_back(kWaypoints, std::move(w.out));
  }
  if (const auto problem = edges_problem(route)) return make_error(*problem);
  const bool edges = has_hard_edge(route);
  if (edges) {
    Writer w;
    put_boundary_edges(w, route.boundary_edges);
    sections.emplace_back(kEdges, std::move(w.out));
  }
  if (!q.error.empty()) return make_error(q.error);

  Writer w;
  w.bytes(kMagic);
  w.u16(kRouteMajorVersion);
  w.u16(edges ? kMinorWithEdges : 0);
  w.u32(0);  // must-understand flags
  w.u32(options.signing_key ? kMayIgnoreSigned : 0U);
  w.u32(static_cast<std::uint32_t>(sections.size()));
  const std::size_t body_length_at = w.out.size();
  w.u32(0);  // body length, patched below
  w.u32(0);  // reserved
  std::size_t offset = kHeaderBytes + kTableEntryBytes * sections.size();
  PlanHasher hasher;
  for (const auto& [id, payload] : sections) {
    w.u16(id);
    // Every 1.0 section may be skipped by a reader that lacks it; the edges section may not: a
    // reader that drove a hard edge as soft would let the body hit the wall.
    w.u16(id == kEdges ? kSectionMustUnderstand : 0);
    w.u32(static_cast<std::uint32_t>(offset));
    w.u32(static_cast<std::uint32_t>(payload.size()));
    w.u32(crc32c(payload));
    offset += payload.size();
    hasher.add_section(id, payload);
  }
  for (const auto& [id, payload] : sections) w.bytes(payload);
  if (w.out.size() + kFileCrcBytes > std::numeric_limits<std::uint32_t>::max()) {
    return make_error("route too large for the .swr format (more than 4 GiB)");
  }
  put_u32_at(w.out, body_length_at, static_cast<std::uint32_t>(w.out.size() + kFileCrcBytes));
  w.u32(crc32c(w.out));
  if (options.signing_key) {
    std::uint8_t sig[kSignatureBytes];
    crypto_sign_detached(sig, nullptr, w.out.data(), w.out.size(), options.signing_key->data());
    w.bytes(sig);
  }
  return Encoded{std::move(w.out), hasher.finish()};
}

}  // namespace

const char* to_string(SignatureState state) {
  switch (state) {
    case SignatureState::unsigned_route: return "unsigned";
    case SignatureState::not_checked: return "signed (not checked: no trusted key)";
    case SignatureState::valid: return "valid";
  }
  return "unknown";
}

Result<std::vector<std::uint8_t>> encode_route(const Route& route, const EncodeOptions& options) {
  auto e = encode(route, options);
  if (!e) return make_error(e.error());
  return std::move(e.value().bytes);
}

Result<PlanHash> plan_hash(const Route& route) {
  auto e = encode(route, {});
  if (!e) return make_error(e.error());
  return e->hash;
}

std::string plan_hash_hex(PlanHash hash) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

Result<DecodedRoute> decode_route(std::span<const std::uint8_t> b, const DecodeOptions& options) {
  const std::size_t size = b.size();
  const std::size_t magic_prefix = std::min(size, kMagic.size());
  if (magic_prefix == 0 || std::memcmp(b.data(), kMagic.data(), magic_prefix) != 0) {
    return make_error("not a swath route file (bad magic)");
  }
  if (size < kHeaderBytes) {
    return make_error("truncated at byte " + std::to_string(size) + ": the header needs " +
                      std::to_string(kHeaderBytes) + " bytes");
  }
  DecodedRoute d;
  d.file_bytes = size;
  d.major = read_u16(b, 8);
  d.minor = read_u16(b, 10);
  d.must_understand_flags = read_u32(b, 12);
  d.may_ignore_flags = read_u32(b, 16);
  const std::uint32_t section_count = read_u32(b, 20);
  const std::uint32_t body_length = read_u32(b, 24);
  if (d.major > kRouteMajorVersion) {
    return make_error("newer major version " + std::to_string(d.major) + "." +
                      std::to_string(d.minor) + " (this reader understands " +
                      std::to_string(kRouteMajorVersion) + ".x)");
  }
  if (d.major < kRouteMajorVersion) {
    return make_error("unsupported major version " + std::to_string(d.major));
  }
  if ((d.must_understand_flags & ~kMustUnderstandKnown) != 0) {
    return make_error("unknown must-understand flag(s) " +
                      hex32(d.must_understand_flags & ~kMustUnderstandKnown));
  }
  const bool is_signed = (d.may_ignore_flags & kMayIgnoreSigned) != 0;
  const std::size_t expected = std::size_t{body_length} + (is_signed ? kSignatureBytes : 0);
  if (size < expected) {
    return make_error("truncated at byte " + std::to_string(size) + ": the file should have " +
                      std::to_string(expected) + " bytes" +
                      (is_signed && size >= body_length ? " (signature missing)" : ""));
  }
  if (size > expected) {
    return make_error(std::to_string(size - expected) + " unexpected bytes after byte " +
                      std::to_string(expected));
  }
  const std::size_t room = body_length >= kHeaderBytes + kFileCrcBytes
                               ? body_length - kHeaderBytes - kFileCrcBytes
                               : 0;
  if (section_count > room / kTableEntryBytes) {
    return make_error("section count " + std::to_string(section_count) +
                      " exceeds the remaining " + std::to_string(room) + " bytes");
  }
  const std::size_t table_end = kHeaderBytes + kTableEntryBytes * section_count;
  if (body_length < table_end + kFileCrcBytes) {
    return make_error("body length " + std::to_string(body_length) +
                      " is shorter than header, section table and file CRC (" +
                      std::to_string(table_end + kFileCrcBytes) + " bytes)");
  }
  // Section table: bounds, order, duplicates and CRCs before the content is parsed.
  struct Entry {
    std::uint16_t id, flags;
    std::uint32_t offset, length;
  };
  std::vector<Entry> entries;
  entries.reserve(section_count);
  std::size_t previous_end = table_end;
  std::array<bool, kLastKnownSection + 1> seen{};
  for (std::uint32_t i = 0; i < section_count; ++i) {
    const std::size_t at = kHeaderBytes + kTableEntryBytes * i;
    Entry e{read_u16(b, at), read_u16(b, at + 2), read_u32(b, at + 4), read_u32(b, at + 8)};
    const std::uint32_t stored_crc = read_u32(b, at + 12);
    const std::string label = "section " + std::to_string(i) + " ('" + section_name(e.id) +
                              "', id " + std::to_string(e.id) + ")";
    if (e.offset < previous_end ||
        static_cast<std::uint64_t>(e.offset) + e.length > body_length - kFileCrcBytes) {
      return make_error(label + " at offset " + std::to_string(e.offset) + " with " +
                        std::to_string(e.length) + " bytes lies outside bytes " +
                        std::to_string(previous_end) + ".." +
                        std::to_string(body_length - kFileCrcBytes));
    }
    previous_end = e.offset + e.length;
    const std::uint32_t crc = crc32c(b.subspan(e.offset, e.length));
    if (crc != stored_crc) {
      return make_error("bad CRC in " + label + ": stored " + hex32(stored_crc) + ", computed " +
                        hex32(crc));
    }
    const bool known = e.id >= 1 && e.id <= kLastKnownSection;
    if (known) {
      if (seen[e.id]) return make_error("duplicate " + label);
      seen[e.id] = true;
    } else if (e.flags & kSectionMustUnderstand) {
      return make_error("unknown must-understand " + label);
    }
    entries.push_back(e);
    d.sections.push_back({e.id, section_name(e.id), e.length});
  }
  const std::uint32_t file_crc = read_u32(b, body_length - kFileCrcBytes);
  const std::uint32_t computed = crc32c(b.first(body_length - kFileCrcBytes));
  if (file_crc != computed) {
    return make_error("bad file CRC: stored " + hex32(file_crc) + ", computed " + hex32(computed));
  }
  if (!init_sodium()) return make_error("libsodium failed to initialise");
  if (!options.trusted_keys.empty()) {
    if (!is_signed) return make_error("route is unsigned but a trusted key is configured");
    if (!signed_by_any(b.first(body_length), b.subspan(body_length, kSignatureBytes),
                       options.trusted_keys)) {
      return make_error("signature does not verify with " +
                        (options.trusted_keys.size() == 1
                             ? std::string("the trusted key")
                             : "any of the " + std::to_string(options.trusted_keys.size()) +
                                   " trusted keys") +
                        " (tampered or signed by another key)");
    }
    d.signature = SignatureState::valid;
  } else {
    d.signature = is_signed ? SignatureState::not_checked : SignatureState::unsigned_route;
  }
  for (std::uint16_t id = 1; id <= kLastRequiredSection; ++id) {
    if (!seen[id]) return make_error(std::string("missing section '") + section_name(id) + "'");
  }
  PlanHasher hasher;
  std::optional<Entry> edges;
  for (const Entry& e : entries) {
    hasher.add_section(e.id, b.subspan(e.offset, e.length));
    Reader r(b, e.offset, e.offset + e.length, std::string("section '") + section_name(e.id) + "'");
    Route& route = d.route;
    switch (e.id) {
      case kSite: read_site(r, route); break;
      case kRobot: read_robot(r, route); break;
      case kBoundary: route.boundary = read_ring(r, "boundary"); break;
      case kObstacles: {
        const std::size_t n = r.count(1, "obstacle");
        route.obstacles.reserve(n);
        for (std::size_t i = 0; i < n && r.ok(); ++i) {
          route.obstacles.push_back(read_ring(r, "obstacle " + std::to_string(i)));
        }
        break;
      }
      case kAdmissible: {
        const std::size_t n = r.count(2, "admissible polygon");
        route.admissible.reserve(n);
        for (std::size_t i = 0; i < n && r.ok(); ++i) {
          const std::string what = "admissible polygon " + std::to_string(i);
          PolygonWithHoles poly;
          poly.outer = read_ring(r, what + " outer");
          const std::size_t holes = r.count(1, what + " hole");
          poly.holes.reserve(holes);
          for (std::size_t h = 0; h < holes && r.ok(); ++h) {
            poly.holes.push_back(read_ring(r, what + " hole " + std::to_string(h)));
          }
          route.admissible.push_back(std::move(poly));
        }
        break;
      }
      case kPoses:
        route.dock = read_pose(r, "dock");
        route.staging = read_pose(r, "staging");
        break;
      case kWaypoints: read_waypoints(r, route, options); break;
      case kEdges: edges = e; continue;  // read last, once the boundary is known
      default: continue;  // unknown, may be skipped
    }
    if (r.ok() && !r.at_end()) {
      r.fail(std::to_string(r.remaining()) + " unused bytes at byte " + std::to_string(r.pos()));
    }
    if (!r.ok()) return make_error(r.error());
  }
  if (edges) {
    Reader r(b, edges->offset, edges->offset + edges->length, "section 'edges'");
    read_boundary_edges(r, d.route);
    if (r.ok() && !r.at_end()) {
      r.fail(std::to_string(r.remaining()) + " unused bytes at byte " + std::to_string(r.pos()));
    }
    if (!r.ok()) return make_error(r.error());
  }
  d.plan_hash = hasher.finish();
  return d;
}

Result<std::vector<std::uint8_t>> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path.string() + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) return make_error(path.string() + ": read error");
  return bytes;
}

Result<DecodedRoute> read_route_file(const std::filesystem::path& path,
                                     const DecodeOptions& options) {
  auto bytes = read_file_bytes(path);
  if (!bytes) return make_error(bytes.error());
  auto d = decode_route(*bytes, options);
  if (!d) return make_error(path.string() + ": " + d.error());
  return d;
}

std::optional<Error> write_route_file(const std::filesystem::path& path,
                                      std::span<const std::uint8_t> bytes,
                                      const std::function<void(int step)>& on_step) {
  const auto step = [&](int n) {
    if (on_step) on_step(n);
  };
  const std::filesystem::path tmp = path.string() + ".tmp";
  const auto sys_error = [&](const std::string& what, const std::filesystem::path& p) {
    return Error{p.string() + ": " + what + ": " + std::strerror(errno)};
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return sys_error("cannot create", tmp);
  // Written in two halves so a crash test can stop between them (a torn temp file).
  const std::size_t half = bytes.size() / 2;
  std::size_t done = 0;
  for (const std::size_t until : {half, bytes.size()}) {
    while (done < until) {
      const ssize_t n = ::write(fd, bytes.data() + done, until - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        auto err = sys_error("write failed", tmp);
        ::close(fd);
        return err;
      }
      done += static_cast<std::size_t>(n);
    }
    step(until == half ? 1 : 2);
  }
  if (::fsync(fd) != 0) {
    auto err = sys_error("fsync failed", tmp);
    ::close(fd);
    return err;
  }
  if (::close(fd) != 0) return sys_error("close failed", tmp);
  step(3);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return sys_error("rename failed", path);
  step(4);
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return sys_error("cannot open directory", dir);
  const int rc = ::fsync(dfd);
  ::close(dfd);
  if (rc != 0) return sys_error("fsync failed", dir);
  step(5);
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------
// Keys

namespace {

constexpr std::string_view kSecretTag = "swath-ed25519-secret";
constexpr std::string_view kPublicTag = "swath-ed25519-public";

std::string to_hex(std::span<const std::uint8_t> b) {
  static constexpr char digits[] = "0123456789abcdef";
  std::string s;
  s.reserve(2 * b.size());
  for (const std::uint8_t v : b) {
    s.push_back(digits[v >> 4]);
    s.push_back(digits[v & 15]);
  }
  return s;
}

template <std::size_t N>
Result<std::array<std::uint8_t, N>> parse_key(std::string_view text, std::string_view tag) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) {
    text.remove_suffix(1);
  }
  if (text.substr(0, tag.size()) != tag || text.size() != tag.size() + 1 + 2 * N ||
      text[tag.size()] != ' ') {
    return make_error("not a key file: expected one line '" + std::string(tag) + " <" +
                      std::to_string(2 * N) + " hex digits>'");
  }
  std::array<std::uint8_t, N> key{};
  const std::string_view hex = text.substr(tag.size() + 1);
  for (std::size_t i = 0; i < N; ++i) {
    int v = 0;
    for (int k = 0; k < 2; ++k) {
      const char c = hex[2 * i + k];
      int digit = 0;
      if (c >= '0' && c <= '9') digit = c - '0';
      else if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
      else if (c >= 'A' && c <= 'F') digit = c - 'A' + 10;
      else return make_error(std::string("bad hex digit '") + c + "' in key");
      v = v * 16 + digit;
    }
    key[i] = static_cast<std::uint8_t>(v);
  }
  return key;
}

template <typename T>
Result<T> load_key(const std::filesystem::path& path, Result<T> (*parse)(std::string_view)) {
  auto bytes = read_file_bytes(path);
  if (!bytes) return make_error(bytes.error());
  auto key = parse(std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()));
  if (!key) return make_error(path.string() + ": " + key.error());
  return key;
}

}  // namespace

Ed25519Keypair generate_keypair() {
  Ed25519Keypair kp;
  if (init_sodium()) crypto_sign_keypair(kp.public_key.data(), kp.secret_key.data());
  return kp;
}

std::string format_public_key(const Ed25519PublicKey& key) {
  return std::string(kPublicTag) + " " + to_hex(key) + "\n";
}
std::string format_secret_key(const Ed25519SecretKey& key) {
  return std::string(kSecretTag) + " " + to_hex(key) + "\n";
}
Result<Ed25519PublicKey> parse_public_key(std::string_view text) {
  if (text.substr(0, kSecretTag.size()) == kSecretTag) {
    return make_error("a secret key, not a public key (give the .pub file swath keygen wrote)");
  }
  return parse_key<32>(text, kPublicTag);
}
Result<Ed25519SecretKey> parse_secret_key(std::string_view text) {
  auto key = parse_key<64>(text, kSecretTag);
  if (!key) return key;
  // libsodium's secret key embeds the public key; a mismatch means a damaged file.
  std::array<std::uint8_t, 32> pk{};
  if (!init_sodium() || crypto_sign_ed25519_sk_to_pk(pk.data(), key->data()) != 0) {
    return make_error("cannot read secret key");
  }
  std::array<std::uint8_t, 32> seed_pk{};
  std::array<std::uint8_t, 64> regenerated{};
  crypto_sign_seed_keypair(seed_pk.data(), regenerated.data(), key->data());
  if (seed_pk != pk) return make_error("secret key is damaged (its two halves do not match)");
  return key;
}
Result<Ed25519PublicKey> load_public_key(const std::filesystem::path& path) {
  return load_key<Ed25519PublicKey>(path, &parse_public_key);
}
Result<Ed25519SecretKey> load_secret_key(const std::filesystem::path& path) {
  return load_key<Ed25519SecretKey>(path, &parse_secret_key);
}

}  // namespace swath
