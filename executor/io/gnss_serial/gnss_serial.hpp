// Thin adapter: the GNSS receiver's serial port (termios, raw 8N1, no flow control) as a
// non-blocking byte source. The bytes go unchanged to Localizer::on_gnss_bytes; parsing and
// timing are not done here. No exceptions; open() reports what failed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "formats/geo/result.hpp"

namespace swath::io {

class GnssSerial {
 public:
  // Opens `device` (e.g. /dev/ttyUSB0, or a pty in tests) at `baud` (9600 ... 921600).
  static Result<GnssSerial> open(const std::string& device, int baud);

  GnssSerial(GnssSerial&& other) noexcept;
  GnssSerial& operator=(GnssSerial&& other) noexcept;
  GnssSerial(const GnssSerial&) = delete;
  GnssSerial& operator=(const GnssSerial&) = delete;
  ~GnssSerial();

  // Waits up to timeout_ms (0: do not wait) for bytes, then reads what is there into `buf`.
  // Returns the bytes read (possibly none); on a device error (unplugged receiver) returns an
  // empty span and sets failed().
  std::span<const std::uint8_t> read_some(std::span<std::uint8_t> buf, int timeout_ms);
  bool failed() const { return failed_; }
  const std::string& last_error() const { return last_error_; }
  int fd() const { return fd_; }

 private:
  explicit GnssSerial(int fd) : fd_(fd) {}
  int fd_ = -1;
  bool failed_ = false;
  std::string last_error_;
};

}  // namespace swath::io
