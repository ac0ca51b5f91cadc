#include "executor/io/route_store/route_store.hpp"

#include <cstdio>
#include <cstring>
#include <string>

namespace swath::exec {
namespace {

std::string pointer_text(char slot, PlanHash hash) {
  return std::string("slot=") + slot + " plan_hash=" + plan_hash_hex(hash) + "\n";
}

}  // namespace

RouteStore::RouteStore(std::filesystem::path dir, std::vector<Ed25519PublicKey> trusted_keys)
    : dir_(std::move(dir)), trusted_keys_(std::move(trusted_keys)) {}

std::filesystem::path RouteStore::slot_path(char slot) const {
  return dir_ / (std::string("slot_") + slot + ".swr");
}

Result<RouteStore::Pointer> RouteStore::read_pointer() const {
  const std::filesystem::path path = dir_ / "active";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return make_error(dir_.string() + ": no route installed (no 'active' pointer)");
  }
  auto bytes = read_file_bytes(path);
  if (!bytes) return make_error(bytes.error());
  const std::string text(bytes->begin(), bytes->end());
  char slot = 0;
  unsigned long long hash = 0;
  if (std::sscanf(text.c_str(), "slot=%c plan_hash=%16llx", &slot, &hash) != 2 ||
      (slot != 'a' && slot != 'b') || text != pointer_text(slot, hash)) {
    return make_error(path.string() + ": damaged pointer file");
  }
  return Pointer{slot, static_cast<PlanHash>(hash)};
}

std::optional<char> RouteStore::active_slot() const {
  auto p = read_pointer();
  if (!p) return std::nullopt;
  return p->slot;
}

std::optional<PlanHash> RouteStore::active_plan_hash() const {
  auto p = read_pointer();
  if (!p) return std::nullopt;
  return p->plan_hash;
}

Result<DecodedRoute> RouteStore::verify(std::span<const std::uint8_t> route_bytes) const {
  DecodeOptions options;
  options.trusted_keys = trusted_keys_;
  auto decoded = decode_route(route_bytes, options);
  if (!decoded) return make_error("route refused: " + decoded.error());
  return decoded;
}

Result<InstallReport> RouteStore::install(std::span<const std::uint8_t> route_bytes,
                                          const StepHook& on_step) {
  return install_route(route_bytes, on_step, true);
}

Result<InstallReport> RouteStore::install_route(std::span<const std::uint8_t> route_bytes,
                                                const StepHook& on_step, bool drop_pending) {
  const auto step = [&](int n) {
    if (on_step) on_step(n);
  };
  auto decoded = verify(route_bytes);
  if (!decoded) return make_error(decoded.error());
  step(1);

  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) return make_error(dir_.string() + ": cannot create store: " + ec.message());
  InstallReport report;
  report.plan_hash = decoded->plan_hash;
  report.signature = decoded->signature;
  auto current = read_pointer();
  if (current) report.replaced = current->plan_hash;
  report.slot = current && current->slot == 'a' ? 'b' : 'a';

  const std::filesystem::path slot = slot_path(report.slot);
  if (auto err = write_route_file(slot, route_bytes, [&](int n) { step(1 + n); })) {
    return make_error(err->message);
  }
  // Read back what the storage holds before pointing at it.
  auto back = read_file_bytes(slot);
  if (!back) return make_error(back.error());
  if (back->size() != route_bytes.size() ||
      std::memcmp(back->data(), route_bytes.data(), route_bytes.size()) != 0) {
    return make_error(slot.string() + ": read-back differs from what was written");
  }
  step(7);
  if (drop_pending) {
    std::filesystem::remove(pending_path(), ec);
    if (ec) return make_error(pending_path().string() + ": cannot remove: " + ec.message());
  }

  const std::string pointer = pointer_text(report.slot, report.plan_hash);
  if (auto err = write_route_file(
          dir_ / "active",
          {reinterpret_cast<const std::uint8_t*>(pointer.data()), pointer.size()},
          [&](int n) { step(7 + n); })) {
    return make_error(err->message);
  }
  return report;
}

Result<DecodedRoute> RouteStore::defer(std::span<const std::uint8_t> route_bytes) {
  auto decoded = verify(route_bytes);
  if (!decoded) return make_error(decoded.error());
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) return make_error(dir_.string() + ": cannot create store: " + ec.message());
  if (auto err = write_route_file(pending_path(), route_bytes)) return make_error(err->message);
  return decoded;
}

std::optional<Result<DecodedRoute>> RouteStore::pending() const {
  std::error_code ec;
  if (!std::filesystem::exists(pending_path(), ec)) return std::nullopt;
  auto bytes = read_file_bytes(pending_path());
  if (!bytes) return Result<DecodedRoute>(make_error(bytes.error()));
  auto decoded = verify(*bytes);
  if (!decoded) return Result<DecodedRoute>(make_error(pending_path().string() + ": " + decoded.error()));
  return decoded;
}

std::optional<Result<InstallReport>> RouteStore::apply_pending() {
  const std::filesystem::path path = pending_path();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  auto bytes = read_file_bytes(path);
  if (!bytes) return Result<InstallReport>(make_error(bytes.error()));
  if (auto refused = verify(*bytes); !refused) {
    std::filesystem::remove(path, ec);  // it will never verify with these keys
    return Result<InstallReport>(make_error(path.string() + ": " + refused.error() + " (removed)"));
  }
  auto report = install_route(*bytes, {}, false);
  if (!report) return Result<InstallReport>(make_error(path.string() + ": " + report.error()));
  std::filesystem::remove(path, ec);
  if (ec) return Result<InstallReport>(make_error(path.string() + ": installed, but cannot remove: " + ec.message()));
  return report;
}

Result<RouteStore::Loaded> RouteStore::load() const {
  auto pointer = read_pointer();
  if (!pointer) return make_error(pointer.error());
  const std::filesystem::path slot = slot_path(pointer->slot);
  auto bytes = read_file_bytes(slot);
  if (!bytes) return make_error(bytes.error());
  DecodeOptions options;
  options.trusted_keys = trusted_keys_;
  auto route = decode_route(*bytes, options);
  if (!route) return make_error(slot.string() + ": " + route.error());
  if (route->plan_hash != pointer->plan_hash) {
    return make_error(slot.string() + ": plan hash " + plan_hash_hex(route->plan_hash) +
                      " is not the " + plan_hash_hex(pointer->plan_hash) + " the pointer names");
  }
  return Loaded{std::move(*bytes), std::move(*route)};
}

Result<DecodedRoute> RouteStore::load_active_route() const {
  auto loaded = load();
  if (!loaded) return make_error(loaded.error());
  return std::move(loaded->route);
}

Result<std::vector<std::uint8_t>> RouteStore::load_active() const {
  auto loaded = load();
  if (!loaded) return make_error(loaded.error());
  return std::move(loaded->bytes);
}

}  // namespace swath::exec
