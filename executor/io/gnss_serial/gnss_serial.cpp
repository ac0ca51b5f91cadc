#include "executor/io/gnss_serial/gnss_serial.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace swath::io {
namespace {

bool baud_constant(int baud, speed_t& out) {
  switch (baud) {
    case 9600: out = B9600; return true;
    case 19200: out = B19200; return true;
    case 38400: out = B38400; return true;
    case 57600: out = B57600; return true;
    case 115200: out = B115200; return true;
    case 230400: out = B230400; return true;
    case 460800: out = B460800; return true;
    case 921600: out = B921600; return true;
    default: return false;
  }
}

std::string errno_text(const char* what, const std::string& device) {
  return std::string(what) + " " + device + ": " + std::strerror(errno);
}

}  // namespace

Result<GnssSerial> GnssSerial::open(const std::string& device, int baud) {
  speed_t speed = 0;
  if (!baud_constant(baud, speed)) {
    return make_error("gnss serial " + device + ": unsupported baud rate " + std::to_string(baud));
  }
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return make_error(errno_text("gnss serial: cannot open", device));
  GnssSerial port(fd);
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return make_error(errno_text("gnss serial: not a tty:", device));
  // Raw: no line editing, no CR/LF translation, no echo, no signals from 0x03, no XON/XOFF;
  // 8 data bits, no parity, one stop bit, receiver on, modem lines ignored.
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_cflag |= CLOCAL | CREAD | CS8;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    return make_error(errno_text("gnss serial: cannot configure", device));
  }
  ::tcflush(fd, TCIFLUSH);  // stale bytes from before the open are of no use
  return port;
}

GnssSerial::GnssSerial(GnssSerial&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), failed_(other.failed_),
      last_error_(std::move(other.last_error_)) {}

GnssSerial& GnssSerial::operator=(GnssSerial&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    failed_ = other.failed_;
    last_error_ = std::move(other.last_error_);
  }
  return *this;
}

GnssSerial::~GnssSerial() {
  if (fd_ >= 0) ::close(fd_);
}

std::span<const std::uint8_t> GnssSerial::read_some(std::span<std::uint8_t> buf, int timeout_ms) {
  if (fd_ < 0 || buf.empty()) return {};
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms < 0 ? 0 : timeout_ms) <= 0) return {};  // timeout or EINTR
  const ssize_t n = ::read(fd_, buf.data(), buf.size());
  if (n > 0) return buf.first(static_cast<std::size_t>(n));
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return {};
  // Readable but nothing to read, or EIO: the other end went away (unplugged USB receiver,
  // closed pty master).
  if (n < 0 || (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
    failed_ = true;
    last_error_ = n < 0 ? std::string("gnss serial read: ") + std::strerror(errno)
                        : std::string("gnss serial read: hang-up");
  }
  return {};
}

}  // namespace swath::io
