// The rear camera through V4L2: negotiates GREY (8-bit) or YUYV at the configured size,
// streams through mmap'ed buffers, and hands out 8-bit grey frames (YUYV's luma). A thin
// adapter: no processing beyond the format conversion; errors name the device and the call.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "formats/geo/result.hpp"

namespace swath::io {

// YUYV (Y0 U Y1 V per two pixels) to 8-bit grey: the luma samples.
void yuyv_to_grey(std::span<const std::uint8_t> yuyv, std::span<std::uint8_t> grey);

class V4l2Camera {
 public:
  static Result<V4l2Camera> open(const std::string& device, int width, int height);
  V4l2Camera(V4l2Camera&& o) noexcept;
  V4l2Camera& operator=(V4l2Camera&&) = delete;
  V4l2Camera(const V4l2Camera&) = delete;
  ~V4l2Camera();
  // A new frame if one is ready (non-blocking): true and `grey()` holds it.
  bool grab();
  std::span<const std::uint8_t> grey() const { return grey_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int fd() const { return fd_; }
  bool yuyv() const { return yuyv_; }

 private:
  V4l2Camera() = default;
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  int fd_ = -1;
  int width_ = 0, height_ = 0;
  bool yuyv_ = false;
  std::vector<Buffer> buffers_;
  std::vector<std::uint8_t> grey_;
};

}  // namespace swath::io
