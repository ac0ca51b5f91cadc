#include "executor/io/camera_v4l2/camera_v4l2.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace swath::io {

namespace {
int xioctl(int fd, unsigned long req, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, req, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}
}  // namespace

void yuyv_to_grey(std::span<const std::uint8_t> yuyv, std::span<std::uint8_t> grey) {
  const std::size_t n = std::min(grey.size(), yuyv.size() / 2);
  for (std::size_t i = 0; i < n; ++i) grey[i] = yuyv[2 * i];
}

Result<V4l2Camera> V4l2Camera::open(const std::string& device, int width, int height) {
  auto fail = [&](int fd, const char* call) {
    const std::string e = device + ": " + call + ": " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return make_error(e);
  };
  const int fd = ::open(device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail(-1, "open");
  v4l2_capability cap{};
  if (xioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) return fail(fd, "VIDIOC_QUERYCAP");
  if (!(cap.capabilities & V4L2_CAP_VIDEO_CAPTURE) || !(cap.capabilities & V4L2_CAP_STREAMING)) {
    errno = ENOTSUP;
    return fail(fd, "not a streaming capture device");
  }
  V4l2Camera cam;
  cam.fd_ = fd;
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(height);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;
  if (xioctl(fd, VIDIOC_S_FMT, &fmt) < 0 || fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_GREY) {
    fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
    if (xioctl(fd, VIDIOC_S_FMT, &fmt) < 0) return fail(-1, "VIDIOC_S_FMT");
    if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV) {
      errno = ENOTSUP;
      return fail(-1, "neither GREY nor YUYV offered");
    }
    cam.yuyv_ = true;
  }
  cam.width_ = static_cast<int>(fmt.fmt.pix.width);
  cam.height_ = static_cast<int>(fmt.fmt.pix.height);
  cam.grey_.resize(static_cast<std::size_t>(cam.width_) * static_cast<std::size_t>(cam.height_));
  v4l2_requestbuffers req{};
  req.count = 4;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd, VIDIOC_REQBUFS, &req) < 0) return fail(-1, "VIDIOC_REQBUFS");
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd, VIDIOC_QUERYBUF, &b) < 0) return fail(-1, "VIDIOC_QUERYBUF");
    void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, b.m.offset);
    if (p == MAP_FAILED) return fail(-1, "mmap");
    cam.buffers_.push_back({p, b.length});
    if (xioctl(fd, VIDIOC_QBUF, &b) < 0) return fail(-1, "VIDIOC_QBUF");
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd, VIDIOC_STREAMON, &type) < 0) return fail(-1, "VIDIOC_STREAMON");
  return cam;
}

V4l2Camera::V4l2Camera(V4l2Camera&& o) noexcept
    : fd_(o.fd_), width_(o.width_), height_(o.height_), yuyv_(o.yuyv_), buffers_(std::move(o.buffers_)), grey_(std::move(o.grey_)) {
  o.fd_ = -1;
  o.buffers_.clear();
}

V4l2Camera::~V4l2Camera() {
  if (fd_ >= 0) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  for (const Buffer& b : buffers_) ::munmap(b.start, b.length);
  if (fd_ >= 0) ::close(fd_);
}

bool V4l2Camera::grab() {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &b) < 0) return false;  // EAGAIN: no frame yet
  const auto* data = static_cast<const std::uint8_t*>(buffers_[b.index].start);
  const std::size_t used = std::min<std::size_t>(b.bytesused, buffers_[b.index].length);
  if (yuyv_) {
    yuyv_to_grey({data, used}, grey_);
  } else {
    std::memcpy(grey_.data(), data, std::min(used, grey_.size()));
  }
  xioctl(fd_, VIDIOC_QBUF, &b);
  return used >= (yuyv_ ? 2 : 1) * grey_.size();
}

}  // namespace swath::io
