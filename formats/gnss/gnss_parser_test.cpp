#include "formats/gnss/gnss_parser.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace swath::gnss {
namespace {

struct Recorder : GnssSink {
  std::vector<Gga> gga;
  std::vector<Rmc> rmc;
  std::vector<Gst> gst;
  std::vector<UniHeading> uni;
  void on_gga(const Gga& g) override { gga.push_back(g); }
  void on_rmc(const Rmc& r) override { rmc.push_back(r); }
  void on_gst(const Gst& g) override { gst.push_back(g); }
  void on_uniheading(const UniHeading& u) override { uni.push_back(u); }
  std::size_t total() const { return gga.size() + rmc.size() + gst.size() + uni.size(); }
};

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

std::string nmea(const std::string& body) {
  char cs[8];
  std::snprintf(cs, sizeof cs, "*%02X\r\n", nmea_checksum(body));
  return "$" + body + cs;
}

std::string unicore(const std::string& body) {
  char cs[16];
  std::snprintf(cs, sizeof cs, "*%08x\r\n", unicore_crc32(body));
  return "#" + body + cs;
}

const std::string kUnicoreVector =
    "#UNIHEADINGA,79,GPS,FINE,2242,167498200,0,0,18,22;SOL_COMPUTED,L1_INT,2.7889,296.7233,"
    "-25.7710,0.0000,0.1127,0.1812,\"999\",49,37,37,0,3,00,1,51*d50af0ea\r\n";
const std::string kGga =
    "$GNGGA,100000.00,4528.68596989,N,00914.03372831,E,4,28,0.6,119.999,M,47.500,M,1.0,0001*56\r\n";
const std::string kRmc =
    "$GNRMC,100000.00,A,4528.68596989,N,00914.03372831,E,0.000,87.74,121226,,,D,V*32\r\n";
const std::string kGst = "$GNGST,100000.00,0.017,0.012,0.012,0.0,0.012,0.012,0.022*4E\r\n";

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(GnssChecksum, PublishedVectors) {
  const std::string body = kUnicoreVector.substr(1, kUnicoreVector.find('*') - 1);
  EXPECT_EQ(unicore_crc32(body), 0xd50af0eaU);
  EXPECT_EQ(nmea_checksum(std::string("GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,"
                                      "55.2,M,,")),
            0x76);
}

TEST(GnssParser, UnicoreTestVector) {
  GnssParser p;
  Recorder r;
  p.feed(bytes(kUnicoreVector), r);
  ASSERT_EQ(r.uni.size(), 1u);
  const UniHeading& u = r.uni[0];
  EXPECT_EQ(u.gps_week, 2242);
  EXPECT_EQ(u.gps_ms, 167498200);
  EXPECT_EQ(u.solution, HeadingSolution::computed);
  EXPECT_EQ(u.pos_type, HeadingPosType::fixed);
  EXPECT_DOUBLE_EQ(u.baseline_m, 2.7889);
  EXPECT_DOUBLE_EQ(u.heading_deg, 296.7233);
  EXPECT_DOUBLE_EQ(u.pitch_deg, -25.7710);
  EXPECT_DOUBLE_EQ(u.heading_sigma_deg, 0.1127);
  EXPECT_DOUBLE_EQ(u.pitch_sigma_deg, 0.1812);
  EXPECT_EQ(p.stats().sentences_ok, 1u);
}

TEST(GnssParser, GgaRmcGstFields) {
  GnssParser p;
  Recorder r;
  p.feed(bytes(kGga + kRmc + kGst), r);
  ASSERT_EQ(r.gga.size(), 1u);
  ASSERT_EQ(r.rmc.size(), 1u);
  ASSERT_EQ(r.gst.size(), 1u);
  EXPECT_NEAR(r.gga[0].lat_deg, 45.0 + 28.68596989 / 60.0, 1e-12);
  EXPECT_NEAR(r.gga[0].lon_deg, 9.0 + 14.03372831 / 60.0, 1e-12);
  EXPECT_EQ(r.gga[0].quality, FixQuality::rtk_fixed);
  EXPECT_EQ(r.gga[0].satellites, 28);
  EXPECT_DOUBLE_EQ(r.gga[0].alt_msl_m, 119.999);
  EXPECT_DOUBLE_EQ(r.gga[0].geoid_sep_m, 47.5);
  EXPECT_DOUBLE_EQ(r.gga[0].diff_age_s, 1.0);
  EXPECT_DOUBLE_EQ(r.gga[0].utc_s, 10 * 3600.0);
  EXPECT_TRUE(r.rmc[0].valid);
  EXPECT_DOUBLE_EQ(r.rmc[0].course_deg, 87.74);
  EXPECT_DOUBLE_EQ(r.gst[0].sigma_lat_m, 0.012);
  EXPECT_DOUBLE_EQ(r.gst[0].sigma_alt_m, 0.022);
}

TEST(GnssParser, SouthWestSpeedAndMissingCourse) {
  GnssParser p;
  Recorder r;
  p.feed(bytes(nmea("GPRMC,235959.50,A,3351.5000,S,15112.2500,W,10.0,,010125,,,A") +
               nmea("GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,")),
         r);
  ASSERT_EQ(r.rmc.size(), 1u);
  EXPECT_NEAR(r.rmc[0].lat_deg, -(33.0 + 51.5 / 60.0), 1e-12);
  EXPECT_NEAR(r.rmc[0].lon_deg, -(151.0 + 12.25 / 60.0), 1e-12);
  EXPECT_NEAR(r.rmc[0].speed_mps, 5.144444, 1e-6);
  EXPECT_EQ(r.rmc[0].course_deg, -1.0);
  EXPECT_NEAR(r.rmc[0].utc_s, 86399.5, 1e-9);
  ASSERT_EQ(r.gga.size(), 1u);
  EXPECT_EQ(r.gga[0].diff_age_s, -1.0);  // empty field keeps "absent"
}

// Each real survey log: every line is a sentence we use, every checksum is right.
TEST(GnssParser, RealSurveyLogsParseCompletely) {
  std::mt19937 rng(7);
  for (const char* site : {"seq01", "seq03", "seq04", "seq05"}) {
    const std::string text = read_file(std::string(SWATH_SOURCE_DIR) + "/sites/" + site +
                                       "/perimeter.nmea");
    ASSERT_FALSE(text.empty()) << site;
    std::map<std::string, std::size_t> expected;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      if (!line.empty()) ++expected[line.substr(0, line[0] == '#' ? 12 : 6)];
    }
    GnssParser p;
    Recorder r;
    // Random chunk sizes, so sentences are split at arbitrary points.
    std::size_t pos = 0;
    while (pos < text.size()) {
      const std::size_t n = std::min<std::size_t>(text.size() - pos, 1 + rng() % 97);
      p.feed(bytes(text).subspan(pos, n), r);
      pos += n;
    }
    EXPECT_EQ(r.gga.size(), expected["$GNGGA"]) << site;
    EXPECT_EQ(r.rmc.size(), expected["$GNRMC"]) << site;
    EXPECT_EQ(r.gst.size(), expected["$GNGST"]) << site;
    EXPECT_EQ(r.uni.size(), expected["#UNIHEADINGA"]) << site;
    EXPECT_GT(r.gga.size(), 1000u) << site;
    EXPECT_EQ(expected.size(), 4u) << site;
    EXPECT_EQ(p.stats().bad_checksum, 0u) << site;
    EXPECT_EQ(p.stats().malformed, 0u) << site;
    EXPECT_EQ(p.stats().overlong, 0u) << site;
    EXPECT_EQ(p.stats().garbage_bytes, 0u) << site;
    EXPECT_EQ(p.stats().sentences_ok, r.total()) << site;
  }
}

TEST(GnssParser, EverySplitPointGivesTheSameEvents) {
  const std::string stream = kGga + kUnicoreVector + kRmc + kGst;
  for (std::size_t k = 0; k <= stream.size(); ++k) {
    GnssParser p;
    Recorder r;
    p.feed(bytes(stream).first(k), r);
    p.feed(bytes(stream).subspan(k), r);
    ASSERT_EQ(r.gga.size(), 1u) << k;
    ASSERT_EQ(r.uni.size(), 1u) << k;
    ASSERT_EQ(r.rmc.size(), 1u) << k;
    ASSERT_EQ(r.gst.size(), 1u) << k;
    EXPECT_DOUBLE_EQ(r.uni[0].heading_deg, 296.7233) << k;
  }
  GnssParser p;
  Recorder r;
  for (std::size_t i = 0; i < stream.size(); ++i) p.feed(bytes(stream).subspan(i, 1), r);
  EXPECT_EQ(r.total(), 4u);
}

TEST(GnssParser, BadChecksumIsCountedAndSkipped) {
  std::string bad = kGga;
  bad[20] = bad[20] == '6' ? '7' : '6';
  std::string bad_uni = kUnicoreVector;
  bad_uni[70] = '9';
  GnssParser p;
  Recorder r;
  p.feed(bytes(bad + bad_uni + kRmc), r);
  EXPECT_EQ(r.gga.size(), 0u);
  EXPECT_EQ(r.uni.size(), 0u);
  EXPECT_EQ(r.rmc.size(), 1u);
  EXPECT_EQ(p.stats().bad_checksum, 2u);
}

TEST(GnssParser, TruncatedLineDoesNotEatTheNext) {
  GnssParser p;
  Recorder r;
  // Cut mid-sentence with no line end, then a sentence; then one with no checksum at all.
  p.feed(bytes(kGga.substr(0, 40) + kUnicoreVector + "$GNGGA,100000.00,4528.6\r\n" + kGst), r);
  EXPECT_EQ(r.uni.size(), 1u);
  EXPECT_EQ(r.gst.size(), 1u);
  EXPECT_EQ(r.gga.size(), 0u);
  EXPECT_EQ(p.stats().malformed, 2u);
}

TEST(GnssParser, OverlongLineLosesNothingAfterIt) {  // NuttX #17769
  GnssParser p;
  Recorder r;
  const std::string longline = "$GNGGA," + std::string(5000, '1') + "\r\n";
  const std::string longline_no_end = "#UNIHEADINGA," + std::string(3000, 'x');
  p.feed(bytes(longline + kGga + longline_no_end + kUnicoreVector + kRmc), r);
  EXPECT_EQ(r.gga.size(), 1u);
  EXPECT_EQ(r.uni.size(), 1u);
  EXPECT_EQ(r.rmc.size(), 1u);
  EXPECT_EQ(p.stats().overlong, 2u);
}

TEST(GnssParser, EmptyFields) {
  GnssParser p;
  Recorder r;
  // No fix yet: position and time empty, still a valid sentence that says "no fix".
  p.feed(bytes(nmea("GNGGA,,,,,,0,00,99.99,,,,,,")), r);
  ASSERT_EQ(r.gga.size(), 1u);
  EXPECT_EQ(r.gga[0].quality, FixQuality::none);
  // A fix claimed without a position is not usable.
  p.feed(bytes(nmea("GNGGA,100000.00,,,,,4,28,0.6,119.9,M,47.5,M,1.0,0001")), r);
  EXPECT_EQ(r.gga.size(), 1u);
  // RMC void with no position is fine; GST without sigma_lat is not.
  p.feed(bytes(nmea("GNRMC,100000.00,V,,,,,,,121226,,,N,V")), r);
  ASSERT_EQ(r.rmc.size(), 1u);
  EXPECT_FALSE(r.rmc[0].valid);
  p.feed(bytes(nmea("GNGST,100000.00,0.017,0.012,0.012,0.0,,0.012,0.022")), r);
  EXPECT_EQ(r.gst.size(), 0u);
  // Entirely empty sentences.
  p.feed(bytes(nmea("GNGGA") + nmea("") + unicore("UNIHEADINGA;")), r);
  EXPECT_EQ(r.total(), 2u);
  EXPECT_EQ(p.stats().malformed, 4u);
  EXPECT_EQ(p.stats().unsupported, 1u);  // "$*00": no address field
}

TEST(GnssParser, InsufficientObsHeading) {
  GnssParser p;
  Recorder r;
  p.feed(bytes(unicore("UNIHEADINGA,88,GPS,FINE,2448,554513200,0,0,18,12;INSUFFICIENT_OBS,NONE,"
                       "0.0000,0.0000,0.0000,0.0000,0.0000,0.0000,\"\",0,0,0,0,0,00,0,0")),
         r);
  ASSERT_EQ(r.uni.size(), 1u);
  EXPECT_EQ(r.uni[0].solution, HeadingSolution::insufficient_obs);
  EXPECT_EQ(r.uni[0].pos_type, HeadingPosType::none);
  EXPECT_EQ(r.uni[0].heading_sigma_deg, 0.0);
}

TEST(GnssParser, HugeAndHighPrecisionValues) {
  GnssParser p;
  Recorder r;
  // PX4 #28348: an implausible but well-formed count is data, not a crash.
  p.feed(bytes(nmea("GNGGA,100000.00,4528.68596989,N,00914.03372831,E,4,200,0.6,119.9,M,47.5,M,"
                    "1.0,0001")),
         r);
  ASSERT_EQ(r.gga.size(), 1u);
  EXPECT_EQ(r.gga[0].satellites, 200);
  // Betaflight #15634: 15-character (and much longer) high-precision fields.
  p.feed(bytes(nmea("GNGGA,100000.00,4528.6859698912,N,00914.0337283100,E,4,28,0.6,"
                    "119.99912345678901234567890123456789,M,47.5,M,1.0,0001")),
         r);
  ASSERT_EQ(r.gga.size(), 2u);
  EXPECT_NEAR(r.gga[1].lat_deg, 45.0 + 28.6859698912 / 60.0, 1e-13);
  EXPECT_NEAR(r.gga[1].alt_msl_m, 119.99912345678901, 1e-9);
  // Values out of range or beyond double are rejected, not wrapped.
  for (const char* body :
       {"GNGGA,100000.00,4528.68,N,00914.03,E,4,99999999999999999999999,0.6,1,M,4,M,1,1",
        "GNGGA,100000.00,4528.68,N,00914.03,E,4,28,0.6,1e400,M,47.5,M,1.0,0001",
        "GNGGA,100000.00,9128.68,N,00914.03,E,4,28,0.6,1,M,47.5,M,1.0,0001",
        "GNGGA,100000.00,4575.00,N,00914.03,E,4,28,0.6,1,M,47.5,M,1.0,0001",
        "GNGGA,256000.00,4528.68,N,00914.03,E,4,28,0.6,1,M,47.5,M,1.0,0001",
        "GNGGA,100000.00,4528.68,X,00914.03,E,4,28,0.6,1,M,47.5,M,1.0,0001",
        "GNGGA,100000.00,4528.68,N,00914.03,E,9,28,0.6,1,M,47.5,M,1.0,0001",
        "GNGGA,100000.00,nan,N,00914.03,E,4,28,0.6,1,M,47.5,M,1.0,0001",
        "GNRMC,100000.00,A,4528.68,N,00914.03,E,0.0,361.0,121226,,,D,V"}) {
    p.feed(bytes(nmea(body)), r);
  }
  p.feed(bytes(unicore("UNIHEADINGA,88,GPS,FINE,2448,554418000,0,0,18,12;SOL_COMPUTED,NARROW_INT,"
                       "0.6,1e999,0,0,0.17,0.34,\"0\",1,1,1,0,3,00,1,51")),
         r);
  EXPECT_EQ(r.total(), 2u);
  EXPECT_EQ(p.stats().malformed, 10u);
}

TEST(GnssParser, GarbageBetweenSentences) {
  std::mt19937 rng(3);
  std::string noise;
  for (int i = 0; i < 4000; ++i) {
    const char c = static_cast<char>(rng() % 256);
    noise += (c == '$' || c == '#') ? 'z' : c;
  }
  GnssParser p;
  Recorder r;
  p.feed(bytes(noise + "\n" + kGga + noise + "\r\n" + kUnicoreVector + "\n\n" + noise + "\n" + kRmc),
         r);
  EXPECT_EQ(r.gga.size(), 1u);
  EXPECT_EQ(r.uni.size(), 1u);
  EXPECT_EQ(r.rmc.size(), 1u);
  EXPECT_GT(p.stats().garbage_bytes, 1000u);
}

TEST(GnssParser, OtherSentencesAreUnsupportedNotErrors) {
  GnssParser p;
  Recorder r;
  p.feed(bytes(nmea("GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00") +
               nmea("PUBX,00,081350.00") + unicore("BESTNAVA,88,GPS;SOL_COMPUTED") + kGga),
         r);
  EXPECT_EQ(r.total(), 1u);
  EXPECT_EQ(p.stats().unsupported, 3u);
  EXPECT_EQ(p.stats().malformed, 0u);
}

}  // namespace
}  // namespace swath::gnss
