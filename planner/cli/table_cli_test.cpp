// `swath table`: rows from plan.json and sim.json, and with --by-site one row per site over its
// runs with mean ± standard deviation (scripts/table2's seeds).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "formats/route/route_test_util.hpp"

namespace swath::cli {
namespace {

namespace fs = std::filesystem;
using testing::run_program;

fs::path fake_run(const fs::path& root, const std::string& name, double duration_s, double eta, bool success) {
  const fs::path d = root / name;
  fs::create_directories(d);
  std::ofstream(d / "plan.json") << R"({"field_area_m2": 100.0, "planned_area_m2": 90.0, "route_length_m": 120.0,)"
                                 << R"( "obstacle_area_m2": 2.0})";
  std::ofstream(d / "sim.json") << R"({"site": "field", "duration_s": )" << duration_s << R"(, "eta_c": )" << eta
                                << R"(, "mission_success": )" << (success ? "true" : "false") << "}";
  return d;
}

TEST(SwathTable, BySiteGivesMeanAndSampleDeviationOverRuns) {
  const fs::path root = fs::temp_directory_path() / ("swath_table_test_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const fs::path a = fake_run(root, "a", 300.0, 0.97, true);
  const fs::path b = fake_run(root, "b", 400.0, 0.99, true);
  const fs::path c = fake_run(root, "c", 500.0, 0.98, false);
  const auto r = run_program("swath table --by-site " + a.string() + " " + b.string() + " " + c.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // Durations 300, 400, 500 s: mean 6:40, sample sd 100 s; eta_c 98.00 ± 1.00 %; speed
  // 120 m / duration: 0.400, 0.300, 0.240 -> 0.313 ± 0.081; two of three succeeded.
  EXPECT_NE(r.out.find("| field | 100.0 | 90.0 | 120.0 | 2.0 | 3 | 6:40 ± 100 s | 98.00 ± 1.00 | 0.313 ± 0.081 | 2/3 |"),
            std::string::npos)
      << r.out;
  const auto missing = run_program("swath table --by-site " + (root / "none").string());
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.out.find("cannot open"), std::string::npos) << missing.out;
  fs::remove_all(root);
}

}  // namespace
}  // namespace swath::cli
