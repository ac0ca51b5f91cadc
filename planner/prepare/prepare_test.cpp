// The six survey sites against the areas in the survey README (= the paper's Table 2).
#include "planner/prepare/prepare.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "formats/site/site.hpp"

namespace swath {
namespace {

namespace fs = std::filesystem;

PreparedSite prepare(const std::string& name) {
  auto site = load_site(fs::path(SWATH_SOURCE_DIR) / "sites" / name);
  if (!site) throw std::runtime_error(site.error());
  return prepare_site(*site);
}

struct Expect {
  const char* site;
  double field_m2;
  double obstacle_m2;
  std::size_t obstacles;
};

class Sites : public ::testing::TestWithParam<Expect> {};

TEST_P(Sites, AreasMatchTheSurvey) {
  const Expect e = GetParam();
  const PreparedSite p = prepare(e.site);
  // README areas are rounded to 0.1 m2; the boundary comes from noisy logs or 1 cm corners.
  EXPECT_NEAR(p.report.field_area_m2, e.field_m2, std::max(0.3, 0.001 * e.field_m2)) << e.site;
  if (!std::isnan(e.obstacle_m2)) {
    EXPECT_NEAR(p.report.obstacle_area_m2, e.obstacle_m2, std::max(0.15, 0.01 * e.obstacle_m2)) << e.site;
  }
  if (e.obstacles > 0) {
    EXPECT_EQ(p.obstacles.size(), e.obstacles) << e.site;
  }
  EXPECT_GE(p.report.components, 1u);
  EXPECT_LT(p.report.admissible_area_m2, p.report.field_area_m2 - p.report.obstacle_area_m2 + 1e-6);
  EXPECT_GT(signed_area_m2(p.boundary), 0);
  // Staging: 0.7 m in front of the dock, facing the dock's way.
  EXPECT_NEAR(distance(p.staging.position(), p.dock.position()), 0.7, 1e-9);
  EXPECT_DOUBLE_EQ(p.staging.yaw_rad, p.dock.yaw_rad);
  const auto j = prepare_report(p);
  for (const char* key : {"field_area_m2", "obstacle_area_m2", "admissible_area_m2", "perimeter", "georef"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"epochs_read", "epochs_used", "vertices", "closure_gap_m"}) {
    EXPECT_TRUE(j["perimeter"].contains(key)) << key;
  }
}

INSTANTIATE_TEST_SUITE_P(Survey, Sites,
                         ::testing::Values(Expect{"seq01", 168.0, 0.0, 0}, Expect{"seq02", 196.1, 0.0, 0},
                                           Expect{"seq03", 372.7, 7.5, 2}, Expect{"seq04", 948.2, 65.2, 17},
                                           Expect{"seq05", 1640.9, 98.5, 3}, Expect{"pv15", 15000.0, std::nan(""), 987}),
                         [](const auto& info) { return std::string(info.param.site); });

TEST(Prepare, Seq05WrongControlPointIsExcluded) {
  const PreparedSite p = prepare("seq05");
  ASSERT_TRUE(p.report.georef.present);
  EXPECT_EQ(p.report.georef.outliers.size(), 1u);
  EXPECT_EQ(p.report.georef.inliers.size(), 4u);
  EXPECT_LT(p.report.georef.rms_residual_m, 0.05);
}

TEST(Prepare, Seq04ClutterIsClusteredAndTheLossReported) {
  const PreparedSite p = prepare("seq04");
  EXPECT_GT(p.report.clusters_merged, 0u);
  EXPECT_LT(p.clusters.size(), p.obstacles.size());
  EXPECT_GT(p.report.absorbed_area_m2, 0.0);
  PrepareOptions off;
  off.cluster = false;
  auto site = load_site(fs::path(SWATH_SOURCE_DIR) / "sites/seq04");
  const PreparedSite raw = prepare_site(*site, off);
  EXPECT_EQ(raw.clusters.size(), raw.obstacles.size());
  // Merging only removes ground, and only a little of it (the paper: "shrinks only slightly").
  EXPECT_LT(p.report.admissible_area_m2, raw.report.admissible_area_m2);
  EXPECT_GT(p.report.admissible_area_m2, 0.97 * raw.report.admissible_area_m2);
}

}  // namespace
}  // namespace swath
