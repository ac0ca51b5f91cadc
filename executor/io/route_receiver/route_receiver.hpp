// The robot's end of `swath flash`: serves one client connection of the flashing protocol
// (formats/flash) against a route store.
//
// An upload is staged in STORE/incoming/<sha256>.part, so a client that reconnects after a
// dropped link resumes where the robot's copy ends. At commit the staged bytes must have the
// offered SHA-256; then the route goes through install_when_idle (RouteStore::install: the
// verification and atomic switch of `swath-exec install`), or, while a mission holds the store
// lock and the client asked for it, into the pending slot for the next dock. A staged upload is
// removed once it is installed, deferred or refused, and when another route is offered.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "formats/flash/flash_link.hpp"
#include "formats/route/route_codec.hpp"

namespace swath::exec {

struct ReceiverConfig {
  std::filesystem::path store_dir;
  std::vector<Ed25519PublicKey> trusted_keys;
  std::vector<std::string> trusted_key_names;  // one per key, for the status ("keys/office.pub")
  int idle_timeout_ms = 15000;  // a client silent this long is dropped
};

class RouteReceiver {
 public:
  // `log` gets one line per session outcome (for the service's stderr / journal).
  explicit RouteReceiver(ReceiverConfig config, std::function<void(const std::string&)> log = {});

  // Answers the client's requests until it closes the connection, a session ends (result or
  // refusal sent), or the client breaks the protocol or stays silent.
  void serve(flash::Connection& client);
  // What `swath flash --status` prints: both slots, the active one, their plan hashes and
  // signatures, the pending route, whether a mission runs, a staged upload, the trusted keys.
  std::string status_text() const;

 private:
  struct Upload;
  enum class Next { more, done };
  Next on_offer(flash::Connection& c, const flash::Offer& offer, Upload& up);
  Next on_chunk(flash::Connection& c, const flash::Chunk& chunk, Upload& up);
  Next on_commit(flash::Connection& c, Upload& up);
  // The answer when the offered bytes are the active route and nothing is pending: a client
  // that lost the link after its commit asks again, and nothing needs to move.
  std::optional<flash::InstallResult> already_active(const flash::Offer& offer) const;
  // Install now, or defer while a mission runs when the client asked; the reply to send.
  flash::Message install_or_defer(std::span<const std::uint8_t> bytes, bool at_dock);
  Next refuse(flash::Connection& c, const std::string& text, bool retry = false);
  std::string describe_route(const std::filesystem::path& file) const;
  std::string describe_signature(std::span<const std::uint8_t> bytes) const;
  std::filesystem::path staging_dir() const { return config_.store_dir / "incoming"; }
  void log(const std::string& line) const;

  ReceiverConfig config_;
  std::function<void(const std::string&)> log_;
  std::string peer_;
};

}  // namespace swath::exec
