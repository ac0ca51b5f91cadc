// candump log files ("candump -L" / canplayer format): one frame per line,
//   (1700000000.123456) can0 123#DEADBEEF
// 3 hex digits for a standard id, 8 for an extended or error frame id, "#R" for a remote
// frame. The writer formats into a fixed buffer (no allocation per frame); the reader
// validates every field and reports the first bad line.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "firmware_bridge/transport.hpp"

namespace swath::fw {

inline constexpr std::size_t kCandumpLineMax = 80;

// Formats one line including the trailing '\n' into buf (at least kCandumpLineMax bytes);
// returns its length, 0 if the iface name is too long or the frame is not a classic frame.
std::size_t format_candump_line(const RxFrame& f, std::string_view iface, char* buf,
                                std::size_t cap);

// Parses one line (trailing whitespace allowed). On success fills `out` (rx_time_us from
// the timestamp) and `iface`; returns false for anything that is not a valid candump line.
bool parse_candump_line(std::string_view line, RxFrame& out, std::string_view& iface);

class CandumpWriter {
 public:
  // Null when the file cannot be created (*error says why).
  static std::unique_ptr<CandumpWriter> open(const std::string& path, std::string iface,
                                             std::string* error);
  ~CandumpWriter();
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;
  void write(const RxFrame& f);
  void write(const can_frame& f, std::int64_t t_us) { write(RxFrame{f, t_us}); }
  void flush();
  std::uint64_t lines() const { return lines_; }

 private:
  CandumpWriter(std::FILE* file, std::string iface) : file_(file), iface_(std::move(iface)) {}
  std::FILE* file_;
  std::string iface_;
  std::uint64_t lines_ = 0;
};

class CandumpReader {
 public:
  static std::unique_ptr<CandumpReader> open(const std::string& path, std::string* error);
  ~CandumpReader();
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;
  // Next frame; false at the end or at a bad line (then error() names the line).
  bool next(RxFrame& out, std::string& iface);
  const std::string& error() const { return error_; }

 private:
  explicit CandumpReader(std::FILE* file) : file_(file) {}
  std::FILE* file_;
  std::uint64_t line_no_ = 0;
  std::string error_;
};

// Replays a log onto a transport: step(now_us) sends every logged frame that is due, with
// the log's timing shifted so its first frame goes at start_us. Only the ids in `ids` are
// sent (empty = all), e.g. the host's commands of a mission against a fresh BaseEmulator.
class CandumpReplayer {
 public:
  CandumpReplayer(CandumpReader& reader, Transport& out, std::int64_t start_us,
                  std::span<const canid_t> ids = {})
      : reader_(reader), out_(out), start_us_(start_us), ids_(ids) {}
  // Returns the number of frames sent in this call.
  int step(std::int64_t now_us);
  bool done() const { return done_; }
  std::uint64_t sent() const { return sent_; }

 private:
  bool wanted(canid_t id) const;
  CandumpReader& reader_;
  Transport& out_;
  std::int64_t start_us_;
  std::span<const canid_t> ids_;
  bool have_pending_ = false, done_ = false, have_first_ = false;
  std::int64_t first_log_us_ = 0;
  RxFrame pending_;
  std::string iface_;
  std::uint64_t sent_ = 0;
};

// Logs every frame sent and received through it to a CandumpWriter (sent frames stamped
// with the transport clock), so a mission's CAN traffic can be inspected and replayed.
class LoggingTransport final : public Transport {
 public:
  LoggingTransport(Transport& inner, CandumpWriter& log) : inner_(inner), log_(log) {}
  SendResult send(const can_frame& frame, std::int64_t deadline_us = 0) override;
  RecvResult receive(RxFrame& out, int timeout_us = 0) override;
  const TransportStats& stats() const override { return inner_.stats(); }
  int fd() const override { return inner_.fd(); }
  std::int64_t now_us() const override { return inner_.now_us(); }

 private:
  Transport& inner_;
  CandumpWriter& log_;
};

}  // namespace swath::fw
