// The `.swr` route file: Route <-> bytes. Byte layout in formats/README.md.
// Decoding never throws and never trusts a length field: every malformed input becomes an
// Error whose message says what is wrong and where.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "formats/geo/result.hpp"
#include "formats/route/route.hpp"

namespace swath {

inline constexpr std::uint16_t kRouteMajorVersion = 1;
// The newest minor version this codec reads and writes (1.1: the boundary edges section). The
// writer stamps a file with the lowest minor that holds its content.
inline constexpr std::uint16_t kRouteMinorVersion = 1;

using Ed25519PublicKey = std::array<std::uint8_t, 32>;
using Ed25519SecretKey = std::array<std::uint8_t, 64>;  // libsodium form: seed || public key

struct EncodeOptions {
  std::optional<Ed25519SecretKey> signing_key;  // set: append an Ed25519 signature
};

struct DecodeOptions {
  // Not empty: the file must carry a signature that verifies with one of these keys;
  // unsigned, tampered or foreign-signed files are refused. Empty: a signature is reported as
  // not_checked.
  std::vector<Ed25519PublicKey> trusted_keys;
  // Waypoints compress to almost nothing on straight runs, so their count is capped here
  // rather than by the input size alone (which still bounds it: <= 63 per token byte).
  std::size_t max_waypoints = 2'000'000;
};

enum class SignatureState : std::uint8_t {
  unsigned_route,  // no signature present
  not_checked,     // signed, but no trusted key was given
  valid,           // signed and verified with one of the trusted keys
};
const char* to_string(SignatureState state);

struct SectionInfo {
  std::uint16_t id = 0;
  std::string name;  // "site", "robot", ... or "unknown"
  std::uint32_t bytes = 0;
};

struct DecodedRoute {
  Route route;
  PlanHash plan_hash = 0;
  std::uint16_t major = 0;
  std::uint16_t minor = 0;
  std::uint32_t must_understand_flags = 0;
  std::uint32_t may_ignore_flags = 0;
  SignatureState signature = SignatureState::unsigned_route;
  std::size_t file_bytes = 0;
  std::vector<SectionInfo> sections;  // in file order, including skipped unknown ones
};

// Fails only on values the format cannot hold (non-finite numbers, coordinates beyond
// +-1000 km, counts beyond 2^32, a site name that is not UTF-8 or holds a control character:
// formats/geo/text.hpp); the message names the field.
Result<std::vector<std::uint8_t>> encode_route(const Route& route, const EncodeOptions& options = {});
Result<DecodedRoute> decode_route(std::span<const std::uint8_t> bytes,
                                  const DecodeOptions& options = {});

// The plan hash of a route as encode_route would write it (without encoding to a file).
Result<PlanHash> plan_hash(const Route& route);
std::string plan_hash_hex(PlanHash hash);  // 16 lowercase hex digits

// File adapters. read_route_file's errors start with the path.
Result<std::vector<std::uint8_t>> read_file_bytes(const std::filesystem::path& path);
Result<DecodedRoute> read_route_file(const std::filesystem::path& path,
                                     const DecodeOptions& options = {});
// Atomic: write PATH.tmp, fsync, rename over PATH, fsync the directory. Returns an error
// message (empty optional on success). `on_step`, for crash tests, runs after each step:
// 1 half the bytes written, 2 all written, 3 fsynced, 4 renamed, 5 directory fsynced.
std::optional<Error> write_route_file(const std::filesystem::path& path,
                                      std::span<const std::uint8_t> bytes,
                                      const std::function<void(int step)>& on_step = {});

// Key files are one line of text: "swath-ed25519-secret <128 hex>" / "swath-ed25519-public <64 hex>".
struct Ed25519Keypair {
  Ed25519PublicKey public_key{};
  Ed25519SecretKey secret_key{};
};
Ed25519Keypair generate_keypair();
std::string format_public_key(const Ed25519PublicKey& key);
std::string format_secret_key(const Ed25519SecretKey& key);
Result<Ed25519PublicKey> parse_public_key(std::string_view text);
Result<Ed25519SecretKey> parse_secret_key(std::string_view text);
Result<Ed25519PublicKey> load_public_key(const std::filesystem::path& path);
Result<Ed25519SecretKey> load_secret_key(const std::filesystem::path& path);

}  // namespace swath
