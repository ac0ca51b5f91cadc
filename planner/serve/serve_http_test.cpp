// swath serve over real HTTP: the built `swath serve` on a free port over a copy of a bundled
// site in a temporary folder, driven with cpp-httplib's client. The refusals the issue names
// (paths outside the sites folder, oversized and malformed bodies, edits that make the site
// invalid, a site changed on disk meanwhile) with their statuses and messages; an invalid edit's
// message is the one `swath prepare` prints for the same files.
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "formats/geo/local_frame.hpp"
#include "formats/route/route_test_util.hpp"

namespace swath {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string geo_ring(const json& ring, const LocalFrame& frame) {
  std::string s = "[";
  for (std::size_t i = 0; i <= ring.size(); ++i) {
    const json& p = ring[i % ring.size()];
    const GeoPoint g = frame.to_geo(Point2{p[0].get<double>(), p[1].get<double>()});
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s[%.10f, %.10f]", i ? ", " : "", g.lon_deg, g.lat_deg);
    s += buf;
  }
  return s + "]";
}

std::string feature_collection(const std::vector<json>& rings, const LocalFrame& frame) {
  std::string s = R"({"type": "FeatureCollection", "features": [)";
  for (std::size_t i = 0; i < rings.size(); ++i) {
    s += (i ? ", " : "") + std::string(R"({"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [)") +
         geo_ring(rings[i], frame) + "]}}";
  }
  return s + "]}";
}

class ServeHttp : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/swath-serve-http-XXXXXX";
    root_ = fs::canonical(::mkdtemp(tmpl));
    fs::create_directories(root_ / "sites");
    fs::copy(fs::path(SWATH_SOURCE_DIR) / "sites" / "seq03", root_ / "sites" / "seq03", fs::copy_options::recursive);
    // A site reached through a symlink that leads out of the sites folder.
    fs::copy(fs::path(SWATH_SOURCE_DIR) / "sites" / "seq03", root_ / "outside", fs::copy_options::recursive);
    fs::create_directory_symlink(root_ / "outside", root_ / "sites" / "evil");
    const fs::path url_file = root_ / "url";
    pid_ = ::fork();
    if (pid_ == 0) {
      std::freopen(url_file.c_str(), "w", stdout);
      std::freopen((root_ / "serve.log").c_str(), "w", stderr);
      const std::string bin = std::string(SWATH_BIN_DIR) + "/swath";
      ::execl(bin.c_str(), bin.c_str(), "serve", (root_ / "sites").c_str(), "-o", (root_ / "out").c_str(), "--port",
              "0", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const std::regex re(R"(swath serve: http://127\.0\.0\.1:(\d+)/)");
    for (int i = 0; i < 200 && port_ == 0; ++i) {
      std::smatch m;
      const std::string text = slurp(url_file);
      if (std::regex_search(text, m, re)) port_ = std::stoi(m[1]);
      else std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  static void TearDownTestSuite() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
    fs::remove_all(root_);
  }
  void SetUp() override { ASSERT_GT(port_, 0) << "swath serve did not print its URL: " << slurp(root_ / "serve.log"); }

  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(60, 0);
    return c;
  }
  static json body(const httplib::Result& r) { return json::parse(r->body, nullptr, false); }
  static fs::path site() { return root_ / "sites" / "seq03"; }
  json model() {
    auto r = client().Get("/api/sites/seq03");
    EXPECT_EQ(r->status, 200) << r->body;
    return body(r);
  }
  httplib::Result post_edit(const json& edit) { return client().Post("/api/sites/seq03/edit", edit.dump(), "application/json"); }
  // A copy of the site with `files` written and site.toml's section `[table]` replaced by
  // `section`, run through `swath prepare`: the CLI's one-line message.
  std::string cli_message(const std::map<std::string, std::string>& files, const std::string& table,
                          const std::string& section) {
    const fs::path copy = root_ / ("cli-" + std::to_string(++copies_));
    fs::copy(site(), copy, fs::copy_options::recursive);
    for (const auto& [name, text] : files) spit(copy / name, text);
    std::string toml = slurp(copy / "site.toml");
    const std::size_t at = toml.find("[" + table + "]");
    const std::size_t end = toml.find("\n[", at + 1);
    toml.replace(at, end == std::string::npos ? std::string::npos : end + 1 - at, section + "\n");
    spit(copy / "site.toml", toml);
    const auto r = testing::run_program("swath prepare " + copy.string() + " -o " + (copy / "out").string() + " 2>&1");
    EXPECT_NE(r.exit_code, 0) << r.out;
    const std::size_t at_msg = r.out.find("swath: ");
    EXPECT_NE(at_msg, std::string::npos) << r.out;
    std::string msg = at_msg == std::string::npos ? r.out : r.out.substr(at_msg + 7);
    msg = msg.substr(0, msg.find('\n'));
    // The copy's folder in the message, as the served site's.
    for (std::size_t p; (p = msg.find(copy.string())) != std::string::npos;) msg.replace(p, copy.string().size(), site().string());
    return msg;
  }
  static void expect_no_leftovers() {
    for (const auto& e : fs::directory_iterator(site())) {
      const std::string n = e.path().filename().string();
      EXPECT_NE(n.rfind(".swath-edit-", 0), 0u) << "staging folder left behind: " << n;
      EXPECT_EQ(n.find(".tmp"), std::string::npos) << "temporary file left behind: " << n;
    }
  }

  static inline fs::path root_;
  static inline pid_t pid_ = -1;
  static inline int port_ = 0;
  static inline int copies_ = 0;
};

TEST_F(ServeHttp, ListsTheSitesInsideTheFolderOnly) {
  auto r = client().Get("/api/sites");
  ASSERT_EQ(r->status, 200);
  const json j = body(r);
  ASSERT_EQ(j["sites"].size(), 1u) << r->body;  // evil leads outside: not listed
  EXPECT_EQ(j["sites"][0]["name"], "seq03");
  EXPECT_FALSE(j["sites"][0]["planned"]);
}

TEST_F(ServeHttp, RefusesPathsOutsideTheSitesFolder) {
  for (const char* path : {"/api/sites/..%2F..%2Fetc%2Fpasswd", "/api/sites/%2e%2e/route", "/api/sites/.hidden",
                           "/api/sites/seq03%2F..%2F..%2Fetc/route", "/api/sites/%2Fetc/route"}) {
    auto r = client().Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 400) << path << ": " << r->body;
    const std::string error = body(r).value("error", "");
    EXPECT_TRUE(error.find("site name") != std::string::npos || error.find("'..' segments are refused") != std::string::npos)
        << r->body;
  }
  auto r = client().Get("/api/sites/evil");
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_NE(body(r).value("error", "").find("outside the sites folder"), std::string::npos) << r->body;
  r = client().Post("/api/sites/evil/edit", R"({"hash":"0"})", "application/json");
  EXPECT_EQ(r->status, 400) << r->body;
  r = client().Get("/api/sites/seq03/file/..%2Fsite.toml");
  EXPECT_EQ(r->status, 400) << r->body;
  r = client().Get("/leaflet/..%2F..%2F..%2Fetc%2Fpasswd");
  EXPECT_EQ(r->status, 404) << r->body;
  EXPECT_EQ(r->body.find("root:"), std::string::npos);
}

TEST_F(ServeHttp, RefusesOversizedAndMalformedBodies) {
  auto r = post_edit(json{{"hash", std::string(9u << 20, 'x')}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_NE(body(r).value("error", "").find("8388608-byte limit"), std::string::npos) << r->body;
  r = client().Post("/api/sites/seq03/edit", "{\"hash\": ", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(body(r).value("error", "").find("not valid JSON"), std::string::npos) << r->body;
  r = post_edit(json{{"boundary", json::array()}});
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(body(r).value("error", "").find("hash"), std::string::npos) << r->body;
  json m = model();
  r = post_edit(json{{"hash", m["hash"]}, {"obstacles", json::array({{{"kind", "obstacle"}, {"ring", json::array({{0, 0}, {1, "a"}, {1, 1}})}}})}});
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(body(r).value("error", ""), R"(obstacles[0].ring vertex 2: expected [x, y] numbers, got [1,"a"])");
  r = post_edit(json{{"hash", m["hash"]}, {"edges", json::array({"hard"})}});
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(body(r).value("error", "").find("one per boundary edge"), std::string::npos) << r->body;
  r = client().Post("/api/sites/seq03/plan", R"({"swath_angle_deg": "east"})", "application/json");
  EXPECT_EQ(r->status, 400) << r->body;
  expect_no_leftovers();
}

TEST_F(ServeHttp, RefusesASelfIntersectingBoundaryWithTheCliMessage) {
  json m = model();
  const std::string toml_before = slurp(site() / "site.toml");
  json boundary = m["boundary"];
  std::swap(boundary[1], boundary[2]);  // a bow tie
  auto r = post_edit(json{{"hash", m["hash"]}, {"boundary", boundary}});
  ASSERT_EQ(r->status, 422) << r->body;
  const std::string msg = body(r)["error"];
  EXPECT_NE(msg.find("boundary is self-intersecting"), std::string::npos) << msg;
  EXPECT_NE(msg.find((site() / "boundary.geojson").string()), std::string::npos) << msg;
  const LocalFrame frame(GeoPoint{m["origin"]["lat"], m["origin"]["lon"], m["origin"]["alt_m"]});
  char origin[160];
  std::snprintf(origin, sizeof origin, "[origin]\nlat = %.12f\nlon = %.12f\nalt_m = %.4f\n", m["origin"]["lat"].get<double>(),
                m["origin"]["lon"].get<double>(), m["origin"]["alt_m"].get<double>());
  EXPECT_EQ(msg, cli_message({{"boundary.geojson", feature_collection({boundary}, frame)}}, "perimeter",
                             std::string("[perimeter]\ngeojson = \"boundary.geojson\"\nedges = \"soft\"\n\n") + origin));
  EXPECT_EQ(slurp(site() / "site.toml"), toml_before);
  EXPECT_FALSE(fs::exists(site() / "boundary.geojson"));
  expect_no_leftovers();
}

TEST_F(ServeHttp, RefusesAnObstacleOutsideTheFieldWithTheCliMessage) {
  json m = model();
  double max_x = -1e9;
  for (const json& p : m["boundary"]) max_x = std::max(max_x, p[0].get<double>());
  json obstacles = m["obstacles"];
  const double x = max_x + 50;
  obstacles.push_back({{"kind", "no_go"}, {"ring", json::array({{x, 0}, {x + 5, 0}, {x + 5, 5}, {x, 5}})}});
  auto r = post_edit(json{{"hash", m["hash"]}, {"obstacles", obstacles}});
  ASSERT_EQ(r->status, 422) << r->body;
  const std::string msg = body(r)["error"];
  EXPECT_NE(msg.find("obstacles.geojson feature 3 lies entirely outside the boundary (no part inside)"), std::string::npos) << msg;
  const LocalFrame frame(GeoPoint{m["origin"]["lat"], m["origin"]["lon"], m["origin"]["alt_m"]});
  std::vector<json> rings;
  for (const json& o : obstacles) rings.push_back(o["ring"]);
  EXPECT_EQ(msg, cli_message({{"obstacles.geojson", feature_collection(rings, frame)}}, "obstacles",
                             "[obstacles]\ngeojson = \"obstacles.geojson\"\n"));
  EXPECT_FALSE(fs::exists(site() / "obstacles.geojson"));
  expect_no_leftovers();
}

TEST_F(ServeHttp, ReviewsThenSavesAnEditAndRefusesOneMadeOnAStaleSite) {
  json m = model();
  json edit = {{"hash", m["hash"]}, {"dock", m["dock"]}, {"edges", m["edges"]}};
  edit["dock"]["heading_deg"] = 90.0;
  edit["edges"][0] = "hard";
  const std::string toml_before = slurp(site() / "site.toml");
  auto r = post_edit(edit);
  ASSERT_EQ(r->status, 200) << r->body;
  const json review = body(r);
  EXPECT_FALSE(review["saved"]);
  EXPECT_NE(review["diff"].get<std::string>().find("+heading_deg = 90"), std::string::npos) << review["diff"];
  EXPECT_NE(review["diff"].get<std::string>().find("-csv = \"dock.csv\""), std::string::npos) << review["diff"];
  EXPECT_EQ(slurp(site() / "site.toml"), toml_before) << "a review wrote the site";

  edit["save"] = true;
  r = post_edit(edit);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_TRUE(body(r)["saved"]);
  const json after = model();
  EXPECT_NEAR(after["dock"]["heading_deg"].get<double>(), 90.0, 1e-6);
  EXPECT_NEAR(after["dock"]["x"].get<double>(), m["dock"]["x"].get<double>(), 1e-4);
  EXPECT_EQ(after["edges"][0], "hard");
  EXPECT_EQ(after["edges"][1], m["edges"][1]);
  EXPECT_NE(after["hash"], m["hash"]);
  expect_no_leftovers();

  // The old hash is stale now; so is the new one once the file changes behind the page.
  r = post_edit(edit);
  EXPECT_EQ(r->status, 409) << r->body;
  spit(site() / "site.toml", slurp(site() / "site.toml") + "# edited by hand\n");
  edit["hash"] = after["hash"];
  edit["dock"]["heading_deg"] = 100.0;
  r = post_edit(edit);
  EXPECT_EQ(r->status, 409) << r->body;
  EXPECT_NE(body(r).value("error", "").find("changed on disk since it was loaded"), std::string::npos) << r->body;
  EXPECT_NE(slurp(site() / "site.toml").find("# edited by hand"), std::string::npos);
}

TEST_F(ServeHttp, UnknownResourcesAreJson404s) {
  auto r = client().Get("/api/nothing");
  EXPECT_EQ(r->status, 404);
  EXPECT_TRUE(body(r).contains("error")) << r->body;
  r = client().Get("/api/jobs/999");
  EXPECT_EQ(r->status, 404);
  r = client().Get("/api/sites/seq03/replay");
  EXPECT_EQ(r->status, 404);
  EXPECT_NE(body(r).value("error", "").find("no mission.mcap"), std::string::npos) << r->body;
}

}  // namespace
}  // namespace swath
