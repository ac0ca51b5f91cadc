// No camera on the build machine: the conversion, and the errors that name the device and call.
#include "executor/io/camera_v4l2/camera_v4l2.hpp"

#include <gtest/gtest.h>

namespace swath::io {
namespace {

TEST(CameraV4l2, YuyvLumaBecomesTheGreyImage) {
  const std::vector<std::uint8_t> yuyv{10, 128, 20, 128, 30, 100, 40, 200};
  std::vector<std::uint8_t> grey(4);
  yuyv_to_grey(yuyv, grey);
  EXPECT_EQ(grey, (std::vector<std::uint8_t>{10, 20, 30, 40}));
  std::vector<std::uint8_t> small(2);
  yuyv_to_grey(yuyv, small);  // never writes past the output
  EXPECT_EQ(small, (std::vector<std::uint8_t>{10, 20}));
}

TEST(CameraV4l2, ErrorsNameTheDeviceAndTheCall) {
  auto missing = V4l2Camera::open("/dev/nonexistent-video", 640, 480);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().rfind("/dev/nonexistent-video: open: ", 0), 0u) << missing.error();
  auto not_video = V4l2Camera::open("/dev/null", 640, 480);
  ASSERT_FALSE(not_video.ok());
  EXPECT_NE(not_video.error().find("/dev/null: VIDIOC_QUERYCAP"), std::string::npos) << not_video.error();
}

}  // namespace
}  // namespace swath::io
