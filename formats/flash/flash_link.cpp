#include "formats/flash/flash_link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>

namespace swath::flash {
namespace {

using Clock = std::chrono::steady_clock;

std::string errno_text(int e) { return std::strerror(e); }

int remaining_ms(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left > 0 ? static_cast<int>(left) : 0;
}

// A link that stops answering is noticed by the kernel within ~11 s even while nobody sends:
// a dropped Wi-Fi client must not hold the robot's only upload slot for the TCP default (2 h).
void tune_socket(int fd) {
  const int one = 1, idle_s = 5, interval_s = 2, probes = 3;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  ::setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &one, sizeof one);
  ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle_s, sizeof idle_s);
  ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &interval_s, sizeof interval_s);
  ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &probes, sizeof probes);
}

Result<addrinfo*> resolve(const Endpoint& e, bool passive, ConnectFailure* failure) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = passive ? AI_PASSIVE : 0;
  addrinfo* list = nullptr;
  const std::string port = std::to_string(e.port);
  const int rc = ::getaddrinfo(e.host.empty() ? nullptr : e.host.c_str(), port.c_str(), &hints, &list);
  if (rc != 0) {
    // A name server that does not answer may answer later; a name it does not know will not.
    if (failure) failure->final = rc != EAI_AGAIN;
    return make_error("cannot resolve '" + e.host + "': " + ::gai_strerror(rc));
  }
  return list;
}

// One address: 0 connected, else the errno of the failure (ETIMEDOUT when the deadline passed).
int connect_one(int fd, const addrinfo* a, Clock::time_point deadline) {
  if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) return 0;
  if (errno != EINPROGRESS) return errno;
  pollfd p{fd, POLLOUT, 0};
  const int ready = ::poll(&p, 1, remaining_ms(deadline));
  if (ready == 0) return ETIMEDOUT;
  if (ready < 0) return errno;
  int err = 0;
  socklen_t len = sizeof err;
  ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
  return err;
}

}  // namespace

Result<Endpoint> parse_endpoint(const std::string& text) {
  Endpoint e;
  std::string port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos) return make_error("'" + text + "': an IPv6 address needs its closing ']'");
    e.host = text.substr(1, close - 1);
    if (close + 1 < text.size()) {
      if (text[close + 1] != ':') return make_error("'" + text + "': expected ':PORT' after ']'");
      port = text.substr(close + 2);
      if (port.empty()) return make_error("'" + text + "': empty port after ':'");
    }
  } else {
    const auto colon = text.rfind(':');
    if (colon != std::string::npos && text.find(':') != colon) {
      return make_error("'" + text + "': write an IPv6 address as [ADDRESS]:PORT");
    }
    e.host = text.substr(0, colon);
    if (colon != std::string::npos) {
      port = text.substr(colon + 1);
      if (port.empty()) return make_error("'" + text + "': empty port after ':'");
    }
  }
  if (e.host.empty()) return make_error("'" + text + "': no host");
  if (!port.empty()) {
    char* end = nullptr;
    const long v = std::strtol(port.c_str(), &end, 10);
    if (*end != '\0' || v < 0 || v > 65535 || port.size() > 5) {
      return make_error("'" + text + "': port '" + port + "' is not a number from 0 to 65535");
    }
    e.port = static_cast<std::uint16_t>(v);
  }
  return e;
}

std::string to_string(const Endpoint& e) {
  const bool v6 = e.host.find(':') != std::string::npos;
  return (v6 ? "[" + e.host + "]" : e.host) + ":" + std::to_string(e.port);
}

Result<Connection> Connection::connect(const Endpoint& to, int timeout_ms, ConnectFailure* failure) {
  ConnectFailure local;
  ConnectFailure& f = failure ? *failure : local;
  auto list = resolve(to, false, &f);
  if (!list) {
    f.message = list.error();
    return make_error(list.error());
  }
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  int last = ETIMEDOUT;
  bool all_refused = true;
  for (const addrinfo* a = *list; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      last = errno;
      all_refused = false;
      continue;
    }
    last = connect_one(fd, a, deadline);
    if (last == 0) {
      ::freeaddrinfo(*list);
      tune_socket(fd);
      return Connection(fd);
    }
    ::close(fd);
    all_refused = all_refused && last == ECONNREFUSED;
  }
  ::freeaddrinfo(*list);
  f.final = all_refused;
  f.message = last == ETIMEDOUT ? "no answer within " + std::to_string(timeout_ms) + " ms" : errno_text(last);
  if (all_refused) f.message += " (nothing listens on port " + std::to_string(to.port) + ")";
  return make_error(f.message);
}

Connection::Connection(int fd) : fd_(fd) {}
Connection::Connection(Connection&& o) noexcept
    : fd_(o.fd_), reader_(std::move(o.reader_)), received_(o.received_) {
  o.fd_ = -1;
}
Connection& Connection::operator=(Connection&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    reader_ = std::move(o.reader_);
    received_ = o.received_;
    o.fd_ = -1;
  }
  return *this;
}
Connection::~Connection() {
  if (fd_ >= 0) ::close(fd_);
}

std::string Connection::peer() const {
  sockaddr_storage ss{};
  socklen_t len = sizeof ss;
  if (::getpeername(fd_, reinterpret_cast<sockaddr*>(&ss), &len) != 0) return "?";
  char host[NI_MAXHOST], port[NI_MAXSERV];
  if (::getnameinfo(reinterpret_cast<sockaddr*>(&ss), len, host, sizeof host, port, sizeof port,
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0) {
    return "?";
  }
  return to_string(Endpoint{host, static_cast<std::uint16_t>(std::atoi(port))});
}

std::optional<Error> Connection::send(const Message& m, int timeout_ms) {
  const std::vector<std::uint8_t> frame = encode_frame(m);
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  std::size_t sent = 0;
  while (sent < frame.size()) {
    const ssize_t n = ::send(fd_, frame.data() + sent, frame.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      return Error{"send: " + errno_text(errno)};
    }
    pollfd p{fd_, POLLOUT, 0};
    const int ready = ::poll(&p, 1, remaining_ms(deadline));
    if (ready == 0) return Error{"send: no progress within " + std::to_string(timeout_ms) + " ms"};
  }
  return std::nullopt;
}

Result<Message> Connection::receive(int timeout_ms, bool* bad_frame) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  std::uint8_t buf[8192];
  if (bad_frame) *bad_frame = false;
  for (;;) {
    auto m = reader_.next();
    if (!m) {
      if (bad_frame) *bad_frame = true;
      return make_error(m.error());
    }
    if (*m) return std::move(**m);
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n > 0) {
      received_ += static_cast<std::uint64_t>(n);
      reader_.feed({buf, static_cast<std::size_t>(n)});
      continue;
    }
    if (n == 0) {
      return make_error(reader_.buffered() > 0 ? "connection closed in the middle of a frame"
                                               : "connection closed by the other side");
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return make_error("receive: " + errno_text(errno));
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, remaining_ms(deadline));
    if (ready == 0) return make_error("no answer within " + std::to_string(timeout_ms) + " ms");
  }
}

Result<Listener> Listener::open(const Endpoint& at) {
  auto list = resolve(at, true, nullptr);
  if (!list) return make_error("listen on " + to_string(at) + ": " + list.error());
  std::string err = "no address";
  for (const addrinfo* a = *list; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      err = "socket: " + errno_text(errno);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) != 0 || ::listen(fd, 4) != 0) {
      err = errno_text(errno);
      ::close(fd);
      continue;
    }
    sockaddr_storage ss{};
    socklen_t len = sizeof ss;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&ss), &len);
    const std::uint16_t port = ss.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&ss)->sin6_port)
                                                        : ntohs(reinterpret_cast<sockaddr_in*>(&ss)->sin_port);
    ::freeaddrinfo(*list);
    return Listener(fd, port);
  }
  ::freeaddrinfo(*list);
  return make_error("listen on " + to_string(at) + ": " + err);
}

Listener::Listener(Listener&& o) noexcept : fd_(o.fd_), port_(o.port_) { o.fd_ = -1; }
Listener::~Listener() {
  if (fd_ >= 0) ::close(fd_);
}

Result<Connection> Listener::accept(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready == 0) return make_error("no client within " + std::to_string(timeout_ms) + " ms");
  if (ready < 0) return make_error("accept: " + errno_text(errno));
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0) return make_error("accept: " + errno_text(errno));
  tune_socket(fd);
  return Connection(fd);
}

}  // namespace swath::flash
