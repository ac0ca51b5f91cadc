// SocketCAN error frames (linux/can/error.h): decoding into TransportStats, shared by every
// transport, and builders so tests and the simulator can inject controller states over a
// transport that has no real controller.
#pragma once

#include <linux/can.h>

#include "firmware_bridge/transport.hpp"

namespace swath::fw {

// Updates bus_off, error_passive, tx_timeouts, bus_off_events and error_frames.
void apply_error_frame(const can_frame& f, TransportStats& stats);

can_frame make_bus_off_frame();
can_frame make_error_passive_frame();
can_frame make_restarted_frame();       // controller back to error-active after bus-off
can_frame make_tx_timeout_frame();

}  // namespace swath::fw
