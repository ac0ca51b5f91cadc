#include "firmware_bridge/candump_log.hpp"

#include <linux/can/error.h>
#include <net/if.h>

#include <cerrno>
#include <cstring>

namespace swath::fw {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool parse_digits(std::string_view s, std::int64_t& v) {
  if (s.empty() || s.size() > 12) return false;
  v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  return true;
}

}  // namespace

std::size_t format_candump_line(const RxFrame& rx, std::string_view iface, char* buf,
                                std::size_t cap) {
  const can_frame& f = rx.frame;
  if (iface.empty() || iface.size() >= IFNAMSIZ || f.len > CAN_MAX_DLEN || cap < kCandumpLineMax) {
    return 0;
  }
  const std::int64_t t = rx.rx_time_us < 0 ? 0 : rx.rx_time_us;
  int n = std::snprintf(buf, cap, "(%lld.%06lld) %.*s ", static_cast<long long>(t / 1'000'000),
                        static_cast<long long>(t % 1'000'000), static_cast<int>(iface.size()),
                        iface.data());
  if (n <= 0) return 0;
  std::size_t p = static_cast<std::size_t>(n);
  const bool eight = (f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) != 0;
  const canid_t id = (f.can_id & CAN_ERR_FLAG) ? (f.can_id & (CAN_ERR_MASK | CAN_ERR_FLAG))
                     : (f.can_id & CAN_EFF_FLAG) ? (f.can_id & CAN_EFF_MASK)
                                                 : (f.can_id & CAN_SFF_MASK);
  for (int shift = eight ? 28 : 8; shift >= 0; shift -= 4) buf[p++] = kHex[(id >> shift) & 0xFu];
  buf[p++] = '#';
  if (f.can_id & CAN_RTR_FLAG) {
    buf[p++] = 'R';
    if (f.len > 0) buf[p++] = static_cast<char>('0' + f.len);
  } else {
    for (unsigned i = 0; i < f.len; ++i) {
      buf[p++] = kHex[f.data[i] >> 4];
      buf[p++] = kHex[f.data[i] & 0xFu];
    }
  }
  buf[p++] = '\n';
  return p;
}

bool parse_candump_line(std::string_view line, RxFrame& out, std::string_view& iface) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) {
    line.remove_suffix(1);
  }
  // "(sec.usec)"
  if (line.size() < 4 || line[0] != '(') return false;
  const std::size_t close = line.find(')');
  const std::size_t dot = line.find('.');
  if (close == std::string_view::npos || dot == std::string_view::npos || dot > close) return false;
  std::int64_t sec = 0, usec = 0;
  if (!parse_digits(line.substr(1, dot - 1), sec)) return false;
  const std::string_view frac = line.substr(dot + 1, close - dot - 1);
  if (frac.size() != 6 || !parse_digits(frac, usec)) return false;
  if (close + 1 >= line.size() || line[close + 1] != ' ') return false;
  std::string_view rest = line.substr(close + 2);
  const std::size_t sp = rest.find(' ');
  if (sp == 0 || sp == std::string_view::npos || sp >= IFNAMSIZ) return false;
  iface = rest.substr(0, sp);
  std::string_view frame = rest.substr(sp + 1);
  // can-utils may append a direction flag (" R"/" T"); we accept and ignore it.
  if (frame.size() > 2 && frame[frame.size() - 2] == ' ') frame.remove_suffix(2);
  const std::size_t hash = frame.find('#');
  if (hash != 3 && hash != 8) return false;
  canid_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int h = hex_value(frame[i]);
    if (h < 0) return false;
    id = (id << 4) | static_cast<canid_t>(h);
  }
  can_frame f{};
  if (hash == 3) {
    if (id > CAN_SFF_MASK) return false;
    f.can_id = id;
  } else if (id & CAN_ERR_FLAG) {
    if (id & ~(CAN_ERR_FLAG | CAN_ERR_MASK)) return false;
    f.can_id = id;
  } else {
    if (id & ~CAN_EFF_MASK) return false;
    f.can_id = id | CAN_EFF_FLAG;
  }
  std::string_view data = frame.substr(hash + 1);
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    f.can_id |= CAN_RTR_FLAG;
    if (data.size() > 2) return false;
    if (data.size() == 2) {
      const int d = data[1] - '0';
      if (d < 0 || d > 8) return false;
      f.len = static_cast<std::uint8_t>(d);
    }
  } else {
    if (data.size() % 2 != 0 || data.size() > 2 * CAN_MAX_DLEN) return false;
    for (std::size_t i = 0; i < data.size(); i += 2) {
      const int hi = hex_value(data[i]), lo = hex_value(data[i + 1]);
      if (hi < 0 || lo < 0) return false;
      f.data[i / 2] = static_cast<std::uint8_t>(hi << 4 | lo);
    }
    f.len = static_cast<std::uint8_t>(data.size() / 2);
  }
  out.frame = f;
  out.rx_time_us = sec * 1'000'000 + usec;
  return true;
}

std::unique_ptr<CandumpWriter> CandumpWriter::open(const std::string& path, std::string iface,
                                                   std::string* error) {
  if (iface.empty() || iface.size() >= IFNAMSIZ || iface.find(' ') != std::string::npos) {
    if (error) *error = "candump log " + path + ": bad interface name '" + iface + "'";
    return nullptr;
  }
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    if (error) *error = "candump log " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  return std::unique_ptr<CandumpWriter>(new CandumpWriter(f, std::move(iface)));
}

CandumpWriter::~CandumpWriter() { std::fclose(file_); }

void CandumpWriter::write(const RxFrame& f) {
  char buf[kCandumpLineMax];
  const std::size_t n = format_candump_line(f, iface_, buf, sizeof buf);
  if (n == 0) return;
  std::fwrite(buf, 1, n, file_);
  ++lines_;
}

void CandumpWriter::flush() { std::fflush(file_); }

std::unique_ptr<CandumpReader> CandumpReader::open(const std::string& path, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) {
    if (error) *error = "candump log " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  return std::unique_ptr<CandumpReader>(new CandumpReader(f));
}

CandumpReader::~CandumpReader() { std::fclose(file_); }

bool CandumpReader::next(RxFrame& out, std::string& iface) {
  char buf[256];
  while (std::fgets(buf, sizeof buf, file_)) {
    ++line_no_;
    std::string_view line(buf);
    if (line.find_first_not_of(" \r\n") == std::string_view::npos) continue;
    std::string_view name;
    if (!parse_candump_line(line, out, name)) {
      error_ = "line " + std::to_string(line_no_) + ": not a candump line";
      return false;
    }
    iface.assign(name);
    return true;
  }
  return false;
}

bool CandumpReplayer::wanted(canid_t id) const {
  if (ids_.empty()) return true;
  for (canid_t w : ids_) {
    if (w == id) return true;
  }
  return false;
}

int CandumpReplayer::step(std::int64_t now_us) {
  int n = 0;
  while (!done_) {
    if (!have_pending_) {
      if (!reader_.next(pending_, iface_)) {
        done_ = true;
        break;
      }
      if (!have_first_) {
        first_log_us_ = pending_.rx_time_us;
        have_first_ = true;
      }
      have_pending_ = true;
    }
    const std::int64_t due_us = start_us_ + (pending_.rx_time_us - first_log_us_);
    if (due_us > now_us) break;
    if (wanted(pending_.frame.can_id) && out_.send(pending_.frame) == SendResult::sent) {
      ++sent_;
      ++n;
    }
    have_pending_ = false;
  }
  return n;
}

SendResult LoggingTransport::send(const can_frame& frame, std::int64_t deadline_us) {
  const SendResult r = inner_.send(frame, deadline_us);
  if (r == SendResult::sent) log_.write(frame, inner_.now_us());
  return r;
}

RecvResult LoggingTransport::receive(RxFrame& out, int timeout_us) {
  const RecvResult r = inner_.receive(out, timeout_us);
  if (r == RecvResult::frame || r == RecvResult::error_frame) log_.write(out);
  return r;
}

}  // namespace swath::fw
