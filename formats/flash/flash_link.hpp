// The flashing protocol over TCP: a connection that sends and receives whole messages with
// deadlines, a listener, and HOST[:PORT] parsing. Blocking calls bounded by timeouts; no
// threads. Used by `swath flash` and `swath-exec receive` alike.
#pragma once

#include <cstdint>
#include <string>

#include "formats/flash/flash_protocol.hpp"
#include "formats/geo/result.hpp"

namespace swath::flash {

struct Endpoint {
  std::string host;
  std::uint16_t port = kDefaultPort;
};
// "HOST", "HOST:PORT", "[IPv6]" or "[IPv6]:PORT"; the error names the part that is wrong.
Result<Endpoint> parse_endpoint(const std::string& text);
std::string to_string(const Endpoint& e);

// Why a connection attempt failed: `final` when retrying cannot help (the name does not resolve,
// the host answers that nobody listens on the port), otherwise a link that may come back.
struct ConnectFailure {
  bool final = false;
  std::string message;
};

class Connection {
 public:
  // Connects within `timeout_ms`; on failure fills `failure` and returns an error (neither
  // names the endpoint: the caller does).
  static Result<Connection> connect(const Endpoint& to, int timeout_ms, ConnectFailure* failure = nullptr);
  explicit Connection(int fd);
  Connection(Connection&& o) noexcept;
  Connection& operator=(Connection&& o) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  // Empty on success, else what failed (peer gone, no progress within `timeout_ms`).
  std::optional<Error> send(const Message& m, int timeout_ms);
  // The next message; an error when none arrives within `timeout_ms`, the peer closed the
  // connection, or its bytes are not a valid frame (then `bad_frame`, if given, is set).
  Result<Message> receive(int timeout_ms, bool* bad_frame = nullptr);
  // Bytes this side has read from the socket, headers included.
  std::uint64_t bytes_received() const { return received_; }
  std::string peer() const;
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  FrameReader reader_;
  std::uint64_t received_ = 0;
};

class Listener {
 public:
  // Binds `at` (host may be a numeric address or a name; port 0: the kernel picks one).
  static Result<Listener> open(const Endpoint& at);
  Listener(Listener&& o) noexcept;
  Listener& operator=(Listener&&) = delete;
  Listener(const Listener&) = delete;
  ~Listener();
  // The next client, or an error after `timeout_ms` (< 0: wait for ever) or when interrupted.
  Result<Connection> accept(int timeout_ms);
  std::uint16_t port() const { return port_; }
  int fd() const { return fd_; }

 private:
  Listener(int fd, std::uint16_t port) : fd_(fd), port_(port) {}
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace swath::flash
