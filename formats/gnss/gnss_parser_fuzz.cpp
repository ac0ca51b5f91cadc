// Feeds arbitrary bytes in two pieces (split point from the first byte) and checks that every
// emitted value is inside the ranges the header documents; a crash or an abort is a finding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "formats/gnss/gnss_parser.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

struct CheckingSink : swath::gnss::GnssSink {
  void on_gga(const swath::gnss::Gga& g) override {
    check(std::abs(g.lat_deg) <= 90.0 && std::abs(g.lon_deg) <= 180.0);
    check(std::isfinite(g.alt_msl_m) && g.hdop >= 0.0 && g.satellites >= 0);
    check(g.utc_s >= 0.0 && g.utc_s < 86401.0);
  }
  void on_rmc(const swath::gnss::Rmc& r) override {
    check(std::abs(r.lat_deg) <= 90.0 && std::abs(r.lon_deg) <= 180.0);
    check(r.speed_mps >= 0.0 && r.course_deg <= 360.0);
  }
  void on_gst(const swath::gnss::Gst& g) override {
    check(g.sigma_lat_m >= 0.0 && g.sigma_lon_m >= 0.0 && std::isfinite(g.sigma_alt_m));
  }
  void on_uniheading(const swath::gnss::UniHeading& u) override {
    check(u.heading_deg >= 0.0 && u.heading_deg <= 360.0 && u.heading_sigma_deg >= 0.0);
    check(u.baseline_m >= 0.0 && std::isfinite(u.pitch_deg));
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  swath::gnss::GnssParser parser;
  CheckingSink sink;
  const std::span<const std::uint8_t> all(data, size);
  const std::size_t split = size == 0 ? 0 : data[0] % (size + 1);
  parser.feed(all.first(split), sink);
  parser.feed(all.subspan(split), sink);
  const auto& s = parser.stats();
  check(s.garbage_bytes <= size);
  return 0;
}
