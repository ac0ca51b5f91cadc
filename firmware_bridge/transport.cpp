#include <linux/can/error.h>
#include <time.h>

#include "firmware_bridge/error_frames.hpp"
#include "firmware_bridge/transport.hpp"

namespace swath::fw {

std::int64_t monotonic_now_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

std::int64_t Transport::now_us() const { return monotonic_now_us(); }

void apply_error_frame(const can_frame& f, TransportStats& stats) {
  ++stats.error_frames;
  const canid_t cls = f.can_id & CAN_ERR_MASK;
  if (cls & CAN_ERR_TX_TIMEOUT) ++stats.tx_timeouts;
  if (cls & CAN_ERR_CRTL) {
    const std::uint8_t ctrl = f.data[1];
    if (ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) stats.error_passive = true;
    if (ctrl & CAN_ERR_CRTL_ACTIVE) stats.error_passive = false;
  }
  if (cls & CAN_ERR_BUSOFF) {
    if (!stats.bus_off) ++stats.bus_off_events;
    stats.bus_off = true;
  }
  if (cls & CAN_ERR_RESTARTED) {
    stats.bus_off = false;
    stats.error_passive = false;
  }
}

namespace {
can_frame error_frame(canid_t cls) {
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | cls;
  f.len = CAN_ERR_DLC;
  return f;
}
}  // namespace

can_frame make_bus_off_frame() { return error_frame(CAN_ERR_BUSOFF); }

can_frame make_error_passive_frame() {
  can_frame f = error_frame(CAN_ERR_CRTL);
  f.data[1] = CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_PASSIVE;
  return f;
}

can_frame make_restarted_frame() {
  can_frame f = error_frame(CAN_ERR_RESTARTED | CAN_ERR_CRTL);
  f.data[1] = CAN_ERR_CRTL_ACTIVE;
  return f;
}

can_frame make_tx_timeout_frame() { return error_frame(CAN_ERR_TX_TIMEOUT); }

}  // namespace swath::fw
