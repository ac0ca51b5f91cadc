// Streaming parser for the GNSS receiver's byte stream: NMEA 0183 GGA, RMC, GST (any talker
// id, XOR checksum) and Unicore #UNIHEADINGA (reflected CRC-32). Shared by site preparation
// (perimeter logs) and the executor (live serial stream). Feeds of any size and split point;
// bad checksums, truncated or overlong lines, empty fields and binary garbage are counted and
// skipped, never fatal. No allocation after construction, no exceptions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace swath::gnss {

enum class FixQuality : std::uint8_t {
  none = 0, single = 1, dgps = 2, pps = 3, rtk_fixed = 4, rtk_float = 5, dead_reckoning = 6,
  manual = 7, simulation = 8
};

struct Gga {
  double utc_s = 0.0;          // seconds of the UTC day
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_msl_m = 0.0;
  double geoid_sep_m = 0.0;    // ellipsoidal height = alt_msl_m + geoid_sep_m
  FixQuality quality = FixQuality::none;
  int satellites = 0;
  double hdop = 0.0;
  double diff_age_s = -1.0;    // -1 when absent
};

struct Rmc {
  double utc_s = 0.0;
  bool valid = false;          // status 'A'
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double speed_mps = 0.0;
  double course_deg = -1.0;    // true, clockwise from north; -1 when absent
};

struct Gst {
  double utc_s = 0.0;
  double rms_m = 0.0;
  double sigma_lat_m = 0.0;
  double sigma_lon_m = 0.0;
  double sigma_alt_m = 0.0;
};

enum class HeadingSolution : std::uint8_t { computed, insufficient_obs, other };
enum class HeadingPosType : std::uint8_t { none, single, psrdiff, float_, fixed, other };

struct UniHeading {
  int gps_week = 0;
  std::int64_t gps_ms = 0;     // milliseconds of the GPS week
  HeadingSolution solution = HeadingSolution::other;
  HeadingPosType pos_type = HeadingPosType::none;  // fixed = *_INT (NARROW_INT, L1_INT, ...)
  double baseline_m = 0.0;
  double heading_deg = 0.0;    // clockwise from true north, master -> slave
  double pitch_deg = 0.0;
  double heading_sigma_deg = 0.0;  // 0 = not initialised
  double pitch_sigma_deg = 0.0;
};

struct ParserStats {
  std::uint64_t sentences_ok = 0;
  std::uint64_t bad_checksum = 0;
  std::uint64_t malformed = 0;     // right checksum, fields unusable
  std::uint64_t overlong = 0;
  std::uint64_t unsupported = 0;   // valid framing, a sentence we do not use
  std::uint64_t garbage_bytes = 0; // bytes outside any sentence
};

// Receives parsed sentences. Implementations must not throw.
class GnssSink {
 public:
  virtual ~GnssSink() = default;
  virtual void on_gga(const Gga&) {}
  virtual void on_rmc(const Rmc&) {}
  virtual void on_gst(const Gst&) {}
  virtual void on_uniheading(const UniHeading&) {}
};

class GnssParser {
 public:
  static constexpr std::size_t kMaxLine = 512;
  void feed(std::span<const std::uint8_t> bytes, GnssSink& sink);
  const ParserStats& stats() const { return stats_; }

 private:
  void finish_line(GnssSink& sink);
  char line_[kMaxLine];
  std::size_t len_ = 0;
  bool in_line_ = false;
  bool overflowed_ = false;
  ParserStats stats_;
};

// Checksums, exposed for the simulator's emitters and tests.
std::uint8_t nmea_checksum(std::span<const char> body);      // XOR of bytes between $ and *
std::uint32_t unicore_crc32(std::span<const char> body);     // bytes between # and *

}  // namespace swath::gnss
