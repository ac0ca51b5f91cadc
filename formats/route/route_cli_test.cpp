// Runs the real binaries: `swath keygen`, `swath inspect`, `swath plan`, `swath-exec install`.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "formats/route/route_codec.hpp"
#include "formats/route/route_test_util.hpp"

namespace swath {
namespace {

namespace fs = std::filesystem;

using testing::CommandResult;

using testing::count_lines;
using testing::run_program;

class RouteCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("route_cli_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::vector<std::uint8_t>& bytes) {
    const fs::path p = dir_ / name;
    EXPECT_FALSE(write_route_file(p, bytes));
    return p.string();
  }
  fs::path dir_;
};

TEST_F(RouteCli, InspectShowsTheRoute) {
  const std::string path = write("r.swr", encode_route(testing::sample_route()).value());
  const CommandResult text = run_program("swath inspect " + path);
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("swath route v1.0"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("signature:  unsigned"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("waypoints:  60 on 2 swaths"), std::string::npos) << text.out;

  const CommandResult js = run_program("swath inspect --json " + path);
  ASSERT_EQ(js.exit_code, 0) << js.out;
  const auto j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["counts"]["waypoints"], 60);
  EXPECT_EQ(j["counts"]["obstacles"], 2);
  EXPECT_EQ(j["site_name"], testing::sample_route().site_name);
  EXPECT_EQ(j["plan_hash"], plan_hash_hex(plan_hash(testing::sample_route()).value()));
  EXPECT_NEAR(j["length_m"]["swath"].get<double>(), 10.0, 1e-6);
  EXPECT_EQ(j["sections"].size(), 7U);
  EXPECT_NEAR(j["robot"]["safety_margin_m"].get<double>(), 0.65, 1e-9);
}

TEST_F(RouteCli, InspectRefusesBadFilesWithOneLine) {
  const auto good = encode_route(testing::sample_route()).value();
  auto truncated = good;
  truncated.resize(good.size() - 7);
  auto damaged = good;
  damaged[good.size() / 2] ^= 0x01;
  auto newer = good;
  newer[8] = 3;
  const std::pair<std::string, std::string> cases[] = {
      {write("t.swr", truncated), "truncated at byte"},
      {write("d.swr", damaged), "bad CRC in section"},
      {write("n.swr", newer), "newer major version 3"},
      {write("f.swr", {'G', 'I', 'F', '8', '9', 'a', 0, 0}), "bad magic"},
      {(dir_ / "missing.swr").string(), "cannot open"},
  };
  for (const auto& [path, what] : cases) {
    const CommandResult r = run_program("swath inspect " + path);
    EXPECT_EQ(r.exit_code, 2) << path << ": " << r.out;
    EXPECT_EQ(count_lines(r.out), 1U) << r.out;
    EXPECT_NE(r.out.find(what), std::string::npos) << r.out;
    EXPECT_EQ(run_program("swath inspect --json " + path).exit_code, 2);
  }
}

TEST_F(RouteCli, KeygenSignInstallVerify) {
  const std::string prefix = (dir_ / "office").string();
  const CommandResult k = run_program("swath keygen -o " + prefix);
  ASSERT_EQ(k.exit_code, 0) << k.out;
  struct stat st {};
  ASSERT_EQ(stat((prefix + ".key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  EXPECT_NE(run_program("swath keygen -o " + prefix).exit_code, 0);  // never overwrites silently
  const std::string other = (dir_ / "other").string();
  ASSERT_EQ(run_program("swath keygen -o " + other).exit_code, 0);

  const auto sk = load_secret_key(prefix + ".key");
  ASSERT_TRUE(sk.ok()) << sk.error();
  const std::string signed_path =
      write("signed.swr", encode_route(testing::sample_route(), {*sk}).value());
  const std::string plain_path = write("plain.swr", encode_route(testing::sample_route()).value());
  const std::string store = (dir_ / "store").string();

  const CommandResult inspected = run_program("swath inspect " + signed_path + " --trusted-key " + prefix + ".pub");
  ASSERT_EQ(inspected.exit_code, 0) << inspected.out;
  EXPECT_NE(inspected.out.find("signature:  valid"), std::string::npos) << inspected.out;
  EXPECT_EQ(run_program("swath inspect " + signed_path + " --trusted-key " + other + ".pub").exit_code, 2);

  const std::string trust = " --store " + store + " --trusted-key " + prefix + ".pub";
  const CommandResult unsigned_install = run_program("swath-exec install " + plain_path + trust);
  EXPECT_NE(unsigned_install.exit_code, 0);
  EXPECT_NE(unsigned_install.out.find("unsigned"), std::string::npos) << unsigned_install.out;
  const CommandResult foreign = run_program("swath-exec install " + signed_path + " --store " + store +
                          " --trusted-key " + other + ".pub");
  EXPECT_NE(foreign.exit_code, 0);
  EXPECT_NE(foreign.out.find("does not verify"), std::string::npos) << foreign.out;
  const CommandResult ok = run_program("swath-exec install " + signed_path + trust);
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find("slot a"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("signature valid"), std::string::npos) << ok.out;
  // Without a trusted key the store takes unsigned routes.
  const CommandResult open_store = run_program("swath-exec install " + plain_path + " --store " + store);
  ASSERT_EQ(open_store.exit_code, 0) << open_store.out;
  EXPECT_NE(open_store.out.find("slot b"), std::string::npos) << open_store.out;
}

// The store's files, to show that a refused install changed nothing.
std::map<std::string, std::string> store_files(const fs::path& store) {
  std::map<std::string, std::string> files;
  for (const char* name : {"active", "slot_a.swr", "slot_b.swr"}) {
    std::ifstream in(store / name, std::ios::binary);
    files[name] = in ? std::string(std::istreambuf_iterator<char>(in), {}) : "(absent)";
  }
  return files;
}

// A 32 KB file claiming 4 million waypoints, every CRC valid: refused by the count check (not by
// a checksum, not by the waypoint limit) with one line, and the store keeps its route.
TEST_F(RouteCli, WaypointCountBeyondTheFileIsRefused) {
  const std::string bomb = write("bomb.swr", testing::waypoint_count_bomb(4'000'000, 32 * 1024));
  ASSERT_EQ(fs::file_size(bomb), 32U * 1024U);
  const CommandResult inspected = run_program("swath inspect " + bomb);
  EXPECT_EQ(inspected.exit_code, 2) << inspected.out;
  EXPECT_EQ(count_lines(inspected.out), 1U) << inspected.out;
  EXPECT_NE(inspected.out.find("waypoint count 4000000 at byte"), std::string::npos) << inspected.out;
  EXPECT_NE(inspected.out.find("cannot fit in the"), std::string::npos) << inspected.out;

  const std::string store = (dir_ / "store").string();
  ASSERT_EQ(run_program("swath-exec install " + write("good.swr", encode_route(testing::sample_route()).value()) +
                " --store " + store).exit_code, 0);
  const auto before = store_files(store);
  const CommandResult installed = run_program("swath-exec install " + bomb + " --store " + store);
  EXPECT_NE(installed.exit_code, 0);
  EXPECT_EQ(count_lines(installed.out), 1U) << installed.out;
  EXPECT_NE(installed.out.find("cannot fit in the"), std::string::npos) << installed.out;
  EXPECT_EQ(store_files(store), before);
}

// A site name with a control character: refused on decode (the terminal never sees the raw
// byte), and the planner refuses to write one.
TEST_F(RouteCli, ControlCharacterInTheSiteNameIsRefused) {
  testing::RouteParts parts(encode_route(testing::sample_route()).value());
  std::vector<std::uint8_t>& site = parts.get(1).payload;
  const std::string name = "seq05\x1b[2J";
  site.erase(site.begin(), site.begin() + 1 + site[0]);
  site.insert(site.begin(), name.begin(), name.end());
  site.insert(site.begin(), static_cast<std::uint8_t>(name.size()));
  const std::string forged = write("forged.swr", parts.build());

  const CommandResult inspected = run_program("swath inspect " + forged);
  EXPECT_EQ(inspected.exit_code, 2) << inspected.out;
  EXPECT_EQ(count_lines(inspected.out), 1U) << inspected.out;
  EXPECT_NE(inspected.out.find("section 'site': site name at byte"), std::string::npos) << inspected.out;
  EXPECT_NE(inspected.out.find("control character U+001B at byte 5"), std::string::npos) << inspected.out;
  EXPECT_EQ(inspected.out.find('\x1b'), std::string::npos) << "the raw escape reached the terminal";

  const std::string store = (dir_ / "store").string();
  const CommandResult installed = run_program("swath-exec install " + forged + " --store " + store);
  EXPECT_NE(installed.exit_code, 0);
  EXPECT_EQ(count_lines(installed.out), 1U) << installed.out;
  EXPECT_NE(installed.out.find("control character U+001B"), std::string::npos) << installed.out;
  EXPECT_FALSE(fs::exists(store + "/active"));
  EXPECT_FALSE(fs::exists(store + "/slot_a.swr"));

  const fs::path site_dir = dir_ / "site";
  fs::create_directories(site_dir);
  std::ofstream(site_dir / "site.toml") << "name = \"seq05\\u0007\"\n[perimeter]\nnmea = \"p.nmea\"\n"
                                           "[dock]\ncsv = \"dock.csv\"\n";
  const CommandResult planned = run_program("swath plan " + site_dir.string() + " -o " + (dir_ / "out").string());
  EXPECT_NE(planned.exit_code, 0);
  EXPECT_EQ(count_lines(planned.out), 1U) << planned.out;
  EXPECT_NE(planned.out.find("key 'name': 'seq05\\x07': control character U+0007 at byte 5"), std::string::npos)
      << planned.out;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "route.swr"));
}

}  // namespace
}  // namespace swath
