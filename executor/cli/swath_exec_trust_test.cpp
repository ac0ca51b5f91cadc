// The robot's signature policy, through the real binaries: keys from `swath keygen`, a robot.toml
// naming them in [security] trusted_keys, `swath-exec install` and `swath-exec run`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "formats/route/route_codec.hpp"
#include "formats/route/route_test_util.hpp"

namespace swath {
namespace {

namespace fs = std::filesystem;

using testing::CommandResult;

using testing::count_lines;
using testing::run_program;
using testing::make_office_keys_and_trusting_robot;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return in ? std::string(std::istreambuf_iterator<char>(in), {}) : "(absent)";
}

class SwathExecTrust : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("swath_exec_trust_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    ASSERT_EQ(make_office_keys_and_trusting_robot(dir_), "");
    // Relative to robot.toml's folder, not to the working directory of the test.
    config_ = write_config("robot.toml", "[security]\ntrusted_keys = [\"keys/office.pub\"]\n");
    office_ = write_route("office.swr", "office.key");
    other_ = write_route("other.swr", "other.key");
    plain_ = write_route("plain.swr", "");
    store_ = (dir_ / "store").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write_config(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / "robot" / name) << text;
    return (dir_ / "robot" / name).string();
  }
  std::string write_route(const std::string& name, const std::string& key) {
    EncodeOptions o;
    if (!key.empty()) o.signing_key = load_secret_key(dir_ / key).value();
    const fs::path p = dir_ / name;
    EXPECT_FALSE(write_route_file(p, encode_route(testing::sample_route(), o).value()));
    return p.string();
  }
  std::map<std::string, std::string> store_files() const {
    return {{"active", slurp(fs::path(store_) / "active")},
            {"slot_a", slurp(fs::path(store_) / "slot_a.swr")},
            {"slot_b", slurp(fs::path(store_) / "slot_b.swr")}};
  }
  CommandResult install(const std::string& route, const std::string& extra = "") {
    return install_with(config_, route, extra);
  }
  CommandResult install_with(const std::string& config, const std::string& route, const std::string& extra = "") {
    return run_program("swath-exec install " + route + " --store " + store_ + " --config " + config + extra);
  }
  // Everything `run` does before it opens a device; the base socket does not exist, so a run
  // that passes the route check ends at the connect.
  CommandResult run_exec(const std::string& config) {
    return run_program("swath-exec run --quiet --store " + store_ + " --config " + config + " --can-socket " +
               (dir_ / "no-base.sock").string());
  }

  fs::path dir_;
  std::string config_, office_, other_, plain_, store_;
};

TEST_F(SwathExecTrust, InstallRefusesUnsignedAndForeignRoutesAndChangesNothing) {
  const auto empty = store_files();
  for (const auto& [route, reason] : {std::pair{plain_, "route is unsigned"}, std::pair{other_, "does not verify"}}) {
    const CommandResult r = install(route);
    EXPECT_NE(r.exit_code, 0) << r.out;
    EXPECT_EQ(count_lines(r.out), 1U) << r.out;
    EXPECT_NE(r.out.find(reason), std::string::npos) << r.out;
    EXPECT_EQ(store_files(), empty) << route;
  }
  const CommandResult ok = install(office_);
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find("slot a"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("signature valid"), std::string::npos) << ok.out;

  // With a route active, a refusal leaves the pointer and both slots as they were.
  const auto installed = store_files();
  for (const std::string& route : {plain_, other_}) {
    const CommandResult r = install(route);
    EXPECT_NE(r.exit_code, 0) << r.out;
    EXPECT_EQ(store_files(), installed) << route;
  }
  // --trusted-key adds to the configured keys, and may come before ROUTE.
  const CommandResult added = run_program("swath-exec install --trusted-key " + (dir_ / "other.pub").string() + " " + other_ +
                                  " --store " + store_ + " --config " + config_);
  ASSERT_EQ(added.exit_code, 0) << added.out;
  EXPECT_NE(added.out.find("slot b"), std::string::npos) << added.out;
  EXPECT_EQ(install(office_, " --trusted-key " + (dir_ / "other.pub").string()).exit_code, 0);
}

TEST_F(SwathExecTrust, RunChecksTheActiveRouteBeforeDriving) {
  // A store filled by an install without keys holds an unsigned route.
  ASSERT_EQ(run_program("swath-exec install " + plain_ + " --store " + store_).exit_code, 0);
  const CommandResult unsigned_run = run_exec(config_);
  EXPECT_NE(unsigned_run.exit_code, 0);
  EXPECT_EQ(count_lines(unsigned_run.out), 1U) << unsigned_run.out;
  EXPECT_NE(unsigned_run.out.find("refusing to drive: "), std::string::npos) << unsigned_run.out;
  EXPECT_NE(unsigned_run.out.find("route is unsigned"), std::string::npos) << unsigned_run.out;
  // Without trusted keys the same store is driven (the run gets as far as the base).
  const std::string open_config = write_config("open.toml", "");
  const CommandResult open_run = run_exec(open_config);
  EXPECT_NE(open_run.out.find("no-base.sock: connect"), std::string::npos) << open_run.out;

  // A signed route passes the check...
  ASSERT_EQ(install(office_).exit_code, 0);
  const CommandResult signed_run = run_exec(config_);
  EXPECT_EQ(signed_run.out.find("refusing"), std::string::npos) << signed_run.out;
  EXPECT_NE(signed_run.out.find("no-base.sock: connect"), std::string::npos) << signed_run.out;

  // ...until its signature is stripped in the store and the CRCs recomputed: the plan hash still
  // matches the pointer, only the key tells.
  const fs::path slot = fs::path(store_) / "slot_b.swr";
  const auto bytes = read_file_bytes(slot).value();
  ASSERT_FALSE(write_route_file(slot, testing::strip_signature(bytes)));
  const CommandResult stripped = run_exec(config_);
  EXPECT_NE(stripped.exit_code, 0);
  EXPECT_EQ(count_lines(stripped.out), 1U) << stripped.out;
  EXPECT_NE(stripped.out.find("refusing to drive: " + slot.string() + ": route is unsigned"), std::string::npos)
      << stripped.out;

  // Signed by a foreign key (installed by someone who trusted it).
  ASSERT_EQ(run_program("swath-exec install " + other_ + " --store " + store_).exit_code, 0);
  const CommandResult foreign = run_exec(config_);
  EXPECT_NE(foreign.exit_code, 0);
  EXPECT_NE(foreign.out.find("refusing to drive: "), std::string::npos) << foreign.out;
  EXPECT_NE(foreign.out.find("does not verify"), std::string::npos) << foreign.out;
}

TEST_F(SwathExecTrust, BadTrustedKeyFilesAreNamed) {
  std::ofstream(dir_ / "robot/keys/garbled.pub") << "hello\n";
  fs::copy_file(dir_ / "office.key", dir_ / "robot/keys/secret.pub");
  const std::pair<std::string, std::string> cases[] = {
      {"missing.pub", "keys/missing.pub: cannot open"},
      {"garbled.pub", "keys/garbled.pub: not a key file: expected one line 'swath-ed25519-public <64 hex digits>'"},
      {"secret.pub", "keys/secret.pub: a secret key, not a public key"},
  };
  ASSERT_EQ(run_program("swath-exec install " + office_ + " --store " + store_).exit_code, 0);
  const auto before = store_files();
  for (const auto& [file, what] : cases) {
    const std::string config = write_config(
        "bad.toml", "[security]\ntrusted_keys = [\"keys/office.pub\", \"keys/" + file + "\"]\n");
    for (const CommandResult& r : {install_with(config, office_), run_exec(config)}) {
      EXPECT_NE(r.exit_code, 0) << r.out;
      EXPECT_EQ(count_lines(r.out), 1U) << r.out;
      EXPECT_NE(r.out.find("bad.toml: key 'security.trusted_keys': "), std::string::npos) << r.out;
      EXPECT_NE(r.out.find(what), std::string::npos) << r.out;
    }
    EXPECT_EQ(store_files(), before) << file;
  }
  const CommandResult flag = run_program("swath-exec install " + office_ + " --store " + store_ + " --trusted-key " +
                                 (dir_ / "robot/keys/garbled.pub").string());
  EXPECT_NE(flag.exit_code, 0);
  EXPECT_NE(flag.out.find("--trusted-key: " + (dir_ / "robot/keys/garbled.pub").string() + ": not a key file"),
            std::string::npos)
      << flag.out;
}

}  // namespace
}  // namespace swath
