// The robot's route store: two slots and an active pointer, so that a power cut at any
// moment of an install leaves either the old or the new route active, never a mix.
//
//   DIR/slot_a.swr, DIR/slot_b.swr   route files
//   DIR/active                       "slot=a plan_hash=<16 hex>\n"
//   DIR/pending.swr                  a route waiting for the next dock (defer())
//
// install() verifies the route first (CRCs, version, signature when trusted keys are set),
// writes the slot the pointer does not name, reads it back, then replaces the pointer by
// write-temp, fsync, rename, fsync(dir). The rename is the only moment the active route
// changes. A route that arrives while a mission runs can wait in DIR/pending.swr, verified the
// same way; apply_pending() installs it before the next mission.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "formats/geo/result.hpp"
#include "formats/route/route_codec.hpp"

namespace swath::exec {

struct InstallReport {
  char slot = 'a';                     // the slot now active
  PlanHash plan_hash = 0;
  std::optional<PlanHash> replaced;    // the route that was active before, if any
  SignatureState signature = SignatureState::unsigned_route;
};

class RouteStore {
 public:
  // Numbered install steps, for crash tests (SWATH_INSTALL_PAUSE_AT in swath-exec):
  // 1 verified; 2-6 slot file written (write_route_file steps 1-5); 7 slot read back;
  // 8-12 pointer written (steps 1-5, the switch is step 11).
  using StepHook = std::function<void(int step)>;

  // `trusted_keys` not empty: install and load_active refuse a route that is unsigned or whose
  // signature verifies with none of them (tampered, or signed by a foreign key).
  explicit RouteStore(std::filesystem::path dir, std::vector<Ed25519PublicKey> trusted_keys = {});

  // Also drops a pending route (before the pointer switch): the newest route flashed wins.
  Result<InstallReport> install(std::span<const std::uint8_t> route_bytes,
                                const StepHook& on_step = {});
  // Verifies the route like install() and keeps it as the pending route (atomically, replacing
  // an earlier one); the active route and both slots are untouched.
  Result<DecodedRoute> defer(std::span<const std::uint8_t> route_bytes);
  // No pending route: nullopt. Otherwise install() of it, then it is removed (a crash in
  // between installs the same route again next time). A pending route that no longer verifies
  // (the trusted keys changed) is removed and the error returned; the active route stays.
  std::optional<Result<InstallReport>> apply_pending();
  // The pending route, verified; nullopt when there is none.
  std::optional<Result<DecodedRoute>> pending() const;
  // The active route's bytes, verified like an install; an error if none is installed.
  Result<std::vector<std::uint8_t>> load_active() const;
  Result<DecodedRoute> load_active_route() const;
  // Which slot the pointer names, if any (no verification).
  std::optional<char> active_slot() const;
  // The active pointer's plan hash, if the pointer is intact (no verification of the slot).
  std::optional<PlanHash> active_plan_hash() const;

  std::filesystem::path slot_path(char slot) const;
  std::filesystem::path pending_path() const { return dir_ / "pending.swr"; }

  const std::filesystem::path& dir() const { return dir_; }

 private:
  struct Pointer {
    char slot;
    PlanHash plan_hash;
  };
  struct Loaded {
    std::vector<std::uint8_t> bytes;
    DecodedRoute route;
  };
  Result<Pointer> read_pointer() const;
  Result<Loaded> load() const;
  Result<DecodedRoute> verify(std::span<const std::uint8_t> route_bytes) const;
  Result<InstallReport> install_route(std::span<const std::uint8_t> route_bytes, const StepHook& on_step,
                                      bool drop_pending);

  std::filesystem::path dir_;
  std::vector<Ed25519PublicKey> trusted_keys_;
};

}  // namespace swath::exec
