#include "formats/gnss/gnss_parser.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <string_view>

namespace swath::gnss {
namespace {

constexpr double kKnotToMps = 1852.0 / 3600.0;

// At most this many comma-separated fields are looked at; longer sentences are not ours.
constexpr std::size_t kMaxFields = 32;

struct Fields {
  std::array<std::string_view, kMaxFields> f{};
  std::size_t n = 0;
  bool too_many = false;
  std::string_view operator[](std::size_t i) const { return i < n ? f[i] : std::string_view{}; }
};

Fields split(std::string_view s) {
  Fields out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = s.find(',', start);
    if (out.n == kMaxFields) {
      out.too_many = true;
      return out;
    }
    out.f[out.n++] = s.substr(start, comma == std::string_view::npos ? s.npos : comma - start);
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// The whole field must be a finite number: "12.5abc", "nan" and overflowing values fail.
bool to_double(std::string_view f, double& out) {
  if (f.empty()) return false;
  const char* first = f.data();
  if (*first == '+') ++first;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(first, f.data() + f.size(), v);
  if (ec != std::errc{} || ptr != f.data() + f.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

bool to_int(std::string_view f, std::int64_t& out) {
  if (f.empty()) return false;
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (ec != std::errc{} || ptr != f.data() + f.size()) return false;
  out = v;
  return true;
}

// Optional numeric field within [lo, hi]: empty keeps the default, anything else must parse.
bool opt_double(std::string_view f, double lo, double hi, double& out) {
  if (f.empty()) return true;
  double v = 0.0;
  if (!to_double(f, v) || v < lo || v > hi) return false;
  out = v;
  return true;
}

bool req_double(std::string_view f, double lo, double hi, double& out) {
  double v = 0.0;
  if (!to_double(f, v) || v < lo || v > hi) return false;
  out = v;
  return true;
}

// hhmmss[.sss] -> seconds of the day; receivers without a time solution leave it empty.
bool parse_utc(std::string_view f, double& out) {
  if (f.empty()) return true;
  if (f.size() < 6) return false;
  double v = 0.0;
  if (!to_double(f, v) || v < 0.0) return false;
  const double hh = std::floor(v / 10000.0);
  const double mm = std::floor((v - hh * 10000.0) / 100.0);
  const double ss = v - hh * 10000.0 - mm * 100.0;
  if (hh > 23.0 || mm > 59.0 || ss >= 61.0) return false;
  out = hh * 3600.0 + mm * 60.0 + ss;
  return true;
}

// (d)ddmm.mmmm plus hemisphere -> signed degrees.
bool parse_angle(std::string_view value, std::string_view hemi, double max_deg, char pos,
                 char neg, double& out) {
  double v = 0.0;
  if (!to_double(value, v) || v < 0.0 || hemi.size() != 1) return false;
  const double deg = std::floor(v / 100.0);
  const double min = v - deg * 100.0;
  if (min >= 60.0) return false;
  double d = deg + min / 60.0;
  if (d > max_deg) return false;
  if (hemi[0] == neg) {
    d = -d;
  } else if (hemi[0] != pos) {
    return false;
  }
  out = d;
  return true;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool parse_hex(std::string_view s, std::uint32_t& out) {
  std::uint32_t v = 0;
  for (const char c : s) {
    const int d = hex_digit(c);
    if (d < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(d);
  }
  out = v;
  return true;
}

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

enum class Outcome { ok, malformed, unsupported };

Outcome parse_gga(const Fields& f, GnssSink& sink) {
  // $xxGGA,utc,lat,N,lon,E,quality,sats,hdop,alt,M,sep,M,age,station
  if (f.n < 15) return Outcome::malformed;
  Gga g;
  std::int64_t q = 0;
  if (!parse_utc(f[1], g.utc_s) || !to_int(f[6], q) || q < 0 || q > 8) return Outcome::malformed;
  g.quality = static_cast<FixQuality>(q);
  const bool has_pos = !f[2].empty() || !f[4].empty();
  if (has_pos || g.quality != FixQuality::none) {
    if (!parse_angle(f[2], f[3], 90.0, 'N', 'S', g.lat_deg) ||
        !parse_angle(f[4], f[5], 180.0, 'E', 'W', g.lon_deg)) {
      return Outcome::malformed;
    }
  }
  std::int64_t sats = 0;
  if (!f[7].empty() && (!to_int(f[7], sats) || sats < 0 || sats > 999)) return Outcome::malformed;
  g.satellites = static_cast<int>(sats);
  if (!opt_double(f[8], 0.0, 1e4, g.hdop) || !opt_double(f[9], -1e4, 1e5, g.alt_msl_m) ||
      !opt_double(f[11], -1e3, 1e3, g.geoid_sep_m) ||
      !opt_double(f[13], 0.0, 1e6, g.diff_age_s)) {
    return Outcome::malformed;
  }
  sink.on_gga(g);
  return Outcome::ok;
}

Outcome parse_rmc(const Fields& f, GnssSink& sink) {
  // $xxRMC,utc,status,lat,N,lon,E,sog_kn,cog_deg,date,magvar,E,mode[,navstatus]
  if (f.n < 12) return Outcome::malformed;
  Rmc r;
  if (!parse_utc(f[1], r.utc_s) || f[2].size() != 1) return Outcome::malformed;
  if (f[2][0] == 'A') {
    r.valid = true;
  } else if (f[2][0] != 'V') {
    return Outcome::malformed;
  }
  if (r.valid || !f[3].empty() || !f[5].empty()) {
    if (!parse_angle(f[3], f[4], 90.0, 'N', 'S', r.lat_deg) ||
        !parse_angle(f[5], f[6], 180.0, 'E', 'W', r.lon_deg)) {
      return Outcome::malformed;
    }
  }
  double sog_kn = 0.0;
  if (!opt_double(f[7], 0.0, 1e4, sog_kn) || !opt_double(f[8], 0.0, 360.0, r.course_deg)) {
    return Outcome::malformed;
  }
  r.speed_mps = sog_kn * kKnotToMps;
  sink.on_rmc(r);
  return Outcome::ok;
}

Outcome parse_gst(const Fields& f, GnssSink& sink) {
  // $xxGST,utc,rms,major,minor,orient,sigma_lat,sigma_lon,sigma_alt
  if (f.n < 9) return Outcome::malformed;
  Gst g;
  if (!parse_utc(f[1], g.utc_s) || !opt_double(f[2], 0.0, 1e6, g.rms_m) ||
      !req_double(f[6], 0.0, 1e6, g.sigma_lat_m) || !req_double(f[7], 0.0, 1e6, g.sigma_lon_m) ||
      !opt_double(f[8], 0.0, 1e6, g.sigma_alt_m)) {
    return Outcome::malformed;
  }
  sink.on_gst(g);
  return Outcome::ok;
}

HeadingPosType pos_type_of(std::string_view s) {
  if (s == "NONE") return HeadingPosType::none;
  if (s == "SINGLE") return HeadingPosType::single;
  if (s == "PSRDIFF") return HeadingPosType::psrdiff;
  if (s.ends_with("_INT")) return HeadingPosType::fixed;
  if (s.ends_with("FLOAT")) return HeadingPosType::float_;
  return HeadingPosType::other;
}

Outcome parse_uniheading(std::string_view header, std::string_view body, GnssSink& sink) {
  // header: UNIHEADINGA,cpu,timeref,timestatus,week,ms,version,reserved,leap,delay
  const Fields h = split(header);
  if (h[0] != "UNIHEADINGA") return Outcome::unsupported;
  const Fields b = split(body);
  if (h.n < 6 || b.n < 8) return Outcome::malformed;
  UniHeading u;
  std::int64_t week = 0;
  if (!to_int(h[4], week) || week < 0 || week > 65535 || !to_int(h[5], u.gps_ms) ||
      u.gps_ms < 0 || u.gps_ms >= 7LL * 86400 * 1000) {
    return Outcome::malformed;
  }
  u.gps_week = static_cast<int>(week);
  if (b[0] == "SOL_COMPUTED") {
    u.solution = HeadingSolution::computed;
  } else if (b[0] == "INSUFFICIENT_OBS") {
    u.solution = HeadingSolution::insufficient_obs;
  }
  u.pos_type = pos_type_of(b[1]);
  if (!req_double(b[2], 0.0, 1e4, u.baseline_m) || !req_double(b[3], 0.0, 360.0, u.heading_deg) ||
      !req_double(b[4], -90.0, 90.0, u.pitch_deg) ||
      !req_double(b[6], 0.0, 360.0, u.heading_sigma_deg) ||
      !req_double(b[7], 0.0, 360.0, u.pitch_sigma_deg)) {
    return Outcome::malformed;
  }
  sink.on_uniheading(u);
  return Outcome::ok;
}

}  // namespace

std::uint8_t nmea_checksum(std::span<const char> body) {
  std::uint8_t c = 0;
  for (const char ch : body) c ^= static_cast<std::uint8_t>(ch);
  return c;
}

std::uint32_t unicore_crc32(std::span<const char> body) {
  std::uint32_t crc = 0;
  for (const char ch : body) {
    crc = kCrcTable[(crc ^ static_cast<std::uint8_t>(ch)) & 0xFFU] ^ (crc >> 8);
  }
  return crc;
}

void GnssParser::feed(std::span<const std::uint8_t> bytes, GnssSink& sink) {
  for (const std::uint8_t b : bytes) {
    if (b == '$' || b == '#') {
      // A start character inside a line means the previous line was cut short; dropping it
      // here (rather than waiting for its end) keeps one damaged line from eating the next.
      if (in_line_) {
        if (overflowed_) {
          ++stats_.overlong;
        } else {
          ++stats_.malformed;
        }
      }
      in_line_ = true;
      overflowed_ = false;
      len_ = 0;
      line_[len_++] = static_cast<char>(b);
      continue;
    }
    if (b == '\r' || b == '\n') {
      if (in_line_) finish_line(sink);
      in_line_ = false;
      continue;
    }
    if (!in_line_) {
      ++stats_.garbage_bytes;
      continue;
    }
    if (len_ == kMaxLine) {
      overflowed_ = true;
      continue;
    }
    line_[len_++] = static_cast<char>(b);
  }
}

void GnssParser::finish_line(GnssSink& sink) {
  if (overflowed_) {
    ++stats_.overlong;
    return;
  }
  const std::string_view line(line_, len_);
  const bool unicore = line[0] == '#';
  const std::size_t star = line.rfind('*');
  const std::size_t digits = unicore ? 8 : 2;
  if (star == std::string_view::npos || line.size() - star - 1 != digits) {
    ++stats_.malformed;
    return;
  }
  const std::string_view body = line.substr(1, star - 1);
  std::uint32_t given = 0;
  if (!parse_hex(line.substr(star + 1), given)) {
    ++stats_.malformed;
    return;
  }
  const std::uint32_t actual = unicore ? unicore_crc32(body) : nmea_checksum(body);
  if (given != actual) {
    ++stats_.bad_checksum;
    return;
  }
  Outcome outcome = Outcome::unsupported;
  if (unicore) {
    const std::size_t semi = body.find(';');
    outcome = semi == std::string_view::npos
                  ? Outcome::malformed
                  : parse_uniheading(body.substr(0, semi), body.substr(semi + 1), sink);
  } else {
    // Address field: two-character talker id (any) plus the sentence type; proprietary
    // sentences start with 'P' and are not ours.
    const std::string_view id = body.substr(0, body.find(','));
    const std::string_view type = id.size() == 5 && id[0] != 'P' ? id.substr(2) : "";
    if (type == "GGA" || type == "RMC" || type == "GST") {
      const Fields f = split(body);
      if (f.too_many) {
        outcome = Outcome::malformed;
      } else if (type == "GGA") {
        outcome = parse_gga(f, sink);
      } else if (type == "RMC") {
        outcome = parse_rmc(f, sink);
      } else {
        outcome = parse_gst(f, sink);
      }
    }
  }
  switch (outcome) {
    case Outcome::ok: ++stats_.sentences_ok; break;
    case Outcome::malformed: ++stats_.malformed; break;
    case Outcome::unsupported: ++stats_.unsupported; break;
  }
}

}  // namespace swath::gnss
