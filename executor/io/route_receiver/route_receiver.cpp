#include "executor/io/route_receiver/route_receiver.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include "executor/io/route_store/route_store.hpp"
#include "executor/io/route_store/store_lock.hpp"
#include "formats/geo/text.hpp"

namespace swath::exec {

namespace fs = std::filesystem;

namespace {

constexpr int kSendTimeoutMs = 10000;

std::string errno_text() { return std::strerror(errno); }

}  // namespace

struct RouteReceiver::Upload {
  bool offered = false;
  flash::Offer offer;
  fs::path part;
  std::uint64_t have = 0;
  int fd = -1;
  ~Upload() {
    if (fd >= 0) ::close(fd);
  }
};

RouteReceiver::RouteReceiver(ReceiverConfig config, std::function<void(const std::string&)> log)
    : config_(std::move(config)), log_(std::move(log)) {}

void RouteReceiver::log(const std::string& line) const {
  if (log_) log_(peer_ + ": " + line);
}

RouteReceiver::Next RouteReceiver::refuse(flash::Connection& c, const std::string& text, bool retry) {
  log("refused: " + text);
  (void)c.send(flash::Refused{retry, text}, kSendTimeoutMs);
  return Next::done;
}

void RouteReceiver::serve(flash::Connection& client) {
  peer_ = client.peer();
  Upload up;
  for (;;) {
    bool bad_frame = false;
    auto m = client.receive(config_.idle_timeout_ms, &bad_frame);
    if (!m) {
      if (bad_frame) {
        refuse(client, "bad request: " + m.error());
      } else if (up.offered) {
        log("upload stopped at byte " + std::to_string(up.have) + " of " + std::to_string(up.offer.size_bytes) +
            " (" + m.error() + "); kept for a resume");
      }
      return;
    }
    Next next = Next::done;
    if (const auto* offer = std::get_if<flash::Offer>(&*m)) {
      next = on_offer(client, *offer, up);
    } else if (const auto* chunk = std::get_if<flash::Chunk>(&*m)) {
      next = on_chunk(client, *chunk, up);
    } else if (std::holds_alternative<flash::Commit>(*m)) {
      next = on_commit(client, up);
    } else if (std::holds_alternative<flash::StatusRequest>(*m)) {
      if (auto err = client.send(flash::Status{status_text()}, kSendTimeoutMs)) log("status: " + err->message);
      next = Next::more;
    } else {
      next = refuse(client, std::string("bad request: a ") + flash::to_string(flash::message_type(*m)) +
                                " message comes from the robot, not to it");
    }
    if (next == Next::done) return;
  }
}

RouteReceiver::Next RouteReceiver::on_offer(flash::Connection& c, const flash::Offer& offer, Upload& up) {
  if (up.offered) return refuse(c, "bad request: a second offer in one session");
  auto running = StoreLock::held_elsewhere(config_.store_dir);
  if (!running) return refuse(c, running.error());
  if (*running && !offer.at_dock) {
    return refuse(c, "a mission is running on this robot (swath-exec run holds " +
                         (config_.store_dir / StoreLock::kFileName).string() +
                         "); the active route stays; flash --at-dock to apply this route at the next dock");
  }
  if (auto same = already_active(offer)) {
    log(same->text);
    if (auto err = c.send(*same, kSendTimeoutMs)) log("result: " + err->message);
    return Next::done;
  }
  std::error_code ec;
  fs::create_directories(staging_dir(), ec);
  if (ec) return refuse(c, staging_dir().string() + ": " + ec.message());
  const std::string name = flash::hex(offer.sha256) + ".part";
  // One upload at a time: a route offered now makes any other staged route obsolete.
  for (const auto& e : fs::directory_iterator(staging_dir(), ec)) {
    if (e.path().filename() != name) fs::remove(e.path(), ec);
  }
  up.part = staging_dir() / name;
  up.fd = ::open(up.part.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (up.fd < 0) return refuse(c, up.part.string() + ": " + errno_text());
  struct stat st{};
  ::fstat(up.fd, &st);
  up.have = static_cast<std::uint64_t>(st.st_size);
  if (up.have > offer.size_bytes && ::ftruncate(up.fd, 0) == 0) up.have = 0;
  if (::lseek(up.fd, static_cast<off_t>(up.have), SEEK_SET) < 0) return refuse(c, up.part.string() + ": " + errno_text());
  up.offered = true;
  up.offer = offer;
  log("offer of " + std::to_string(offer.size_bytes) + " bytes (sha256 " + flash::hex(offer.sha256).substr(0, 16) +
      (offer.at_dock ? ", at dock" : "") + "), resuming at byte " + std::to_string(up.have));
  if (auto err = c.send(flash::Resume{up.have}, kSendTimeoutMs)) {
    log("resume: " + err->message);
    return Next::done;
  }
  return Next::more;
}

RouteReceiver::Next RouteReceiver::on_chunk(flash::Connection& c, const flash::Chunk& chunk, Upload& up) {
  if (!up.offered) return refuse(c, "bad request: a chunk before any offer");
  if (chunk.offset != up.have) {
    return refuse(c, "bad request: chunk at byte " + std::to_string(chunk.offset) + ", expected byte " +
                         std::to_string(up.have));
  }
  if (up.have + chunk.data.size() > up.offer.size_bytes) {
    return refuse(c, "bad request: chunk ends at byte " + std::to_string(up.have + chunk.data.size()) +
                         ", beyond the offered " + std::to_string(up.offer.size_bytes));
  }
  std::size_t done = 0;
  while (done < chunk.data.size()) {
    const ssize_t n = ::write(up.fd, chunk.data.data() + done, chunk.data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return refuse(c, up.part.string() + ": write: " + errno_text());
    done += static_cast<std::size_t>(n);
  }
  up.have += chunk.data.size();
  return Next::more;
}

RouteReceiver::Next RouteReceiver::on_commit(flash::Connection& c, Upload& up) {
  if (!up.offered) return refuse(c, "bad request: a commit before any offer");
  if (up.have != up.offer.size_bytes) {
    return refuse(c, "bad request: commit at byte " + std::to_string(up.have) + " of " +
                         std::to_string(up.offer.size_bytes));
  }
  ::close(up.fd);
  up.fd = -1;
  auto bytes = read_file_bytes(up.part);
  std::error_code ec;
  fs::remove(up.part, ec);
  if (!bytes) return refuse(c, bytes.error());
  const flash::Sha256 got = flash::sha256(*bytes);
  if (got != up.offer.sha256) {
    return refuse(c,
                  "upload damaged: its SHA-256 " + flash::hex(got).substr(0, 16) + "... is not the offered " +
                      flash::hex(up.offer.sha256).substr(0, 16) + "...; send it again",
                  true);
  }
  const flash::Message reply = install_or_defer(*bytes, up.offer.at_dock);
  if (const auto* r = std::get_if<flash::Refused>(&reply)) return refuse(c, r->text, r->retry);
  log(std::get<flash::InstallResult>(reply).text);
  if (auto err = c.send(reply, kSendTimeoutMs)) log("result: " + err->message);
  return Next::done;
}

std::optional<flash::InstallResult> RouteReceiver::already_active(const flash::Offer& offer) const {
  const RouteStore store(config_.store_dir, config_.trusted_keys);
  std::error_code ec;
  if (fs::exists(store.pending_path(), ec)) return std::nullopt;
  auto active = store.load_active();  // verified as at start-up: a route the keys now refuse is no match
  if (!active || active->size() != offer.size_bytes || flash::sha256(*active) != offer.sha256) return std::nullopt;
  auto route = decode_route(*active);
  if (!route) return std::nullopt;
  return flash::InstallResult{flash::Outcome::installed, route->plan_hash, route->plan_hash,
                              "already active in slot " + std::string(1, store.active_slot().value_or('?')) +
                                  ": active plan hash " + plan_hash_hex(route->plan_hash) + ", nothing changed"};
}

flash::Message RouteReceiver::install_or_defer(std::span<const std::uint8_t> bytes, bool at_dock) {
  RouteStore store(config_.store_dir, config_.trusted_keys);
  bool running = false;
  auto report = install_when_idle(store, bytes, {}, &running);
  if (report) {
    std::string text = "installed into slot " + std::string(1, report->slot) + ": active plan hash " +
                       plan_hash_hex(report->plan_hash) + ", signature " + to_string(report->signature);
    if (report->replaced) text += ", replaced " + plan_hash_hex(*report->replaced);
    return flash::InstallResult{flash::Outcome::installed, report->plan_hash, report->plan_hash, text};
  }
  if (!running || !at_dock) return flash::Refused{false, report.error()};
  auto deferred = store.defer(bytes);
  if (!deferred) return flash::Refused{false, deferred.error()};
  const PlanHash active = store.active_plan_hash().value_or(0);
  return flash::InstallResult{flash::Outcome::deferred, deferred->plan_hash, active,
                              "deferred: a mission is running; plan hash " + plan_hash_hex(deferred->plan_hash) +
                                  " (signature " + to_string(deferred->signature) +
                                  ") is applied when the next mission starts at the dock; active stays " +
                                  plan_hash_hex(active)};
}

std::string RouteReceiver::describe_signature(std::span<const std::uint8_t> bytes) const {
  auto open = decode_route(bytes);
  if (!open) return "damaged";
  if (open->signature == SignatureState::unsigned_route) return "unsigned";
  for (std::size_t i = 0; i < config_.trusted_keys.size(); ++i) {
    DecodeOptions o;
    o.trusted_keys = {config_.trusted_keys[i]};
    if (decode_route(bytes, o)) {
      return "signed by " + (i < config_.trusted_key_names.size() ? config_.trusted_key_names[i] : "trusted key");
    }
  }
  return config_.trusted_keys.empty() ? "signed (no trusted keys here to check it)"
                                      : "signed by a key this robot does not trust";
}

std::string RouteReceiver::describe_route(const fs::path& file) const {
  std::error_code ec;
  if (!fs::exists(file, ec)) return "empty";
  auto bytes = read_file_bytes(file);
  if (!bytes) return bytes.error();
  auto route = decode_route(*bytes);
  if (!route) return "damaged: " + route.error();
  return "plan hash " + plan_hash_hex(route->plan_hash) + ", " + std::to_string(bytes->size()) + " bytes, site \"" +
         escaped_text(route->route.site_name) + "\", " + std::to_string(route->route.waypoints.size()) +
         " waypoints, " + describe_signature(*bytes);
}

std::string RouteReceiver::status_text() const {
  const RouteStore store(config_.store_dir, config_.trusted_keys);
  std::ostringstream s;
  s << "store " << config_.store_dir.string() << "\n";
  auto running = StoreLock::held_elsewhere(config_.store_dir);
  s << "mission: "
    << (!running ? running.error() : *running ? std::string("running (swath-exec run holds run.lock)") : "not running")
    << "\n";
  const std::optional<char> active = store.active_slot();
  if (active) {
    s << "active: slot " << *active << ", plan hash " << plan_hash_hex(*store.active_plan_hash()) << "\n";
  } else {
    s << "active: none (" << store.load_active().error() << ")\n";
  }
  for (char slot : {'a', 'b'}) {
    s << "slot " << slot << ": " << describe_route(store.slot_path(slot)) << (active == slot ? " [active]" : "")
      << "\n";
  }
  s << "pending: " << describe_route(store.pending_path());
  std::error_code ec;
  if (fs::exists(store.pending_path(), ec)) s << " (applied when the next mission starts at the dock)";
  s << "\n";
  for (const auto& e : fs::directory_iterator(staging_dir(), ec)) {
    s << "upload: " << fs::file_size(e.path(), ec) << " bytes staged of sha256 " << e.path().stem().string() << "\n";
  }
  s << "trusted keys: ";
  if (config_.trusted_keys.empty()) s << "none (every intact route is accepted)";
  for (std::size_t i = 0; i < config_.trusted_key_names.size(); ++i) s << (i ? ", " : "") << config_.trusted_key_names[i];
  return s.str();
}

}  // namespace swath::exec
