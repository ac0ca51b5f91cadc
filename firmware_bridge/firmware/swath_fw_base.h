/* The base MCU's firmware: its half of the swath CAN protocol (../PROTOCOL.md) in freestanding
 * C99, the code that is flashed and the code the simulator runs (BaseEmulator wraps it).
 *
 * - Frames: host commands are decoded and checked (CRC, dlc, counter); feedback is sent at its
 *   periods (EncoderFb 10 ms, StatusFb 50 ms, BatteryFb, ChargerFb and BaseHeartbeat 100 ms,
 *   VersionFb 1 s) and at once on an event (StatusFb and FaultFb when a fault latches or
 *   clears, FaultFb when a reset is refused).
 * - Watchdog: armed by the first applied WheelCmd after boot or a reset; no fresh WheelCmd for
 *   watchdog_timeout_ms latches the fault; the wheels ramp to zero at the stop deceleration.
 * - Latches: e-stop, motor fault, lift, tilt and bumper latch at once. A latch clears only on
 *   an operator reset (a press of the reset input or a RearmCmd), refused while a fault input is
 *   present; after a reset the wheels move only once a fresh zero WheelCmd has arrived.
 * - Blade interlock: the tool output is on only while no fault is latched, the drive is
 *   enabled and a fresh ToolCmd{on} newer than tool_timeout_ms followed a fresh ToolCmd{off}.
 * - Boot: swath_fw_init() holds the outputs off; the first swath_fw_poll() samples the inputs,
 *   sends VersionFb and a BaseHeartbeat{booting} and starts the schedules.
 *
 * Everything the firmware touches goes through swath_fw_hw (function pointers and a context).
 * Time is a wrapping millisecond clock. No heap, no recursion, no floating point, fixed-size
 * state (sizeof(swath_fw_base)). Not reentrant: call every function from one context (the main
 * loop); an input interrupt should set a flag that the main loop turns into
 * swath_fw_inputs_changed(). */
#ifndef SWATH_FW_BASE_H
#define SWATH_FW_BASE_H

#include <stdint.h>

#include "swath_fw_proto.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SWATH_FW_VERSION_MAJOR 1u
#define SWATH_FW_VERSION_MINOR 0u
#define SWATH_FW_VERSION_PATCH 0u

/* Frames read per poll at most: a flood cannot stall the loop. */
#define SWATH_FW_MAX_RX_PER_POLL 1024u

typedef struct {
  uint8_t estop;        /* the e-stop circuit is open */
  uint8_t motor_fault;  /* a motor driver reports a fault */
  uint8_t lift;         /* a wheel lift switch is open */
  uint8_t bumper;       /* the bumper is pressed */
  uint8_t reset_button; /* the operator's reset input is pressed (acts on a press) */
  uint8_t charger_contact;
  int32_t tilt_urad;    /* tilt from level, micro-radians; INT32_MAX for a failed sensor */
} swath_fw_inputs;

typedef struct {
  uint16_t voltage_mv;
  int32_t current_ma;    /* + = discharging */
  uint16_t soc_permille; /* 0..1000 */
  uint8_t charge_state;  /* swath_fw_charge_state, from the charger */
} swath_fw_power;

typedef enum { SWATH_FW_RX_NONE = 0, SWATH_FW_RX_FRAME = 1, SWATH_FW_RX_OTHER = 2 } swath_fw_rx_result;

/* The hardware. Every hook gets ctx. */
typedef struct {
  void* ctx;
  uint32_t (*millis)(void* ctx); /* a wrapping millisecond clock */
  /* Next received frame: SWATH_FW_RX_FRAME (out filled), SWATH_FW_RX_NONE (queue empty) or
   * SWATH_FW_RX_OTHER (an error frame or similar: skipped, the next is read). */
  swath_fw_rx_result (*can_receive)(void* ctx, swath_fw_frame* out);
  /* Queues a frame; the driver drops it if it cannot leave within timeout_ms. 0 = queued. */
  int (*can_send)(void* ctx, const swath_fw_frame* f, uint32_t timeout_ms);
  /* Wheel surface speed set-points and the ramp the motor drivers reach them with. */
  void (*set_wheels)(void* ctx, int16_t left_mm_s, int16_t right_mm_s, uint32_t ramp_mm_s2);
  void (*set_tool)(void* ctx, uint8_t on);
  void (*read_encoders)(void* ctx, int32_t* left_ticks, int32_t* right_ticks); /* running counts */
  void (*read_inputs)(void* ctx, swath_fw_inputs* out);
  void (*read_power)(void* ctx, swath_fw_power* out);
} swath_fw_hw;

typedef struct {
  uint32_t watchdog_timeout_ms; /* < the WheelCmd resync window (5 x 50 ms) */
  uint32_t watchdog_stop_ms;    /* time to stop from max_wheel_speed_mm_s after a fault */
  uint32_t tool_timeout_ms;     /* tool off without a fresh ToolCmd */
  uint32_t max_wheel_speed_mm_s; /* commands are clamped to it */
  uint32_t accel_mm_s2;          /* the ramp of normal driving */
  int32_t max_tilt_urad;         /* |tilt| beyond it latches the lift/tilt fault */
} swath_fw_config;

typedef enum {
  SWATH_FW_CONFIG_OK = 0,
  SWATH_FW_CONFIG_WATCHDOG = 1,      /* watchdog_timeout_ms not in (0, resync window) */
  SWATH_FW_CONFIG_TIMES = 2,         /* watchdog_stop_ms or tool_timeout_ms is 0 */
  SWATH_FW_CONFIG_TILT = 3,          /* max_tilt_urad not in (0, pi/2) */
  SWATH_FW_CONFIG_SPEED = 4,         /* max speed not in (0, 32767] mm/s or accel is 0 */
  SWATH_FW_CONFIG_HW = 5             /* a hardware hook is missing */
} swath_fw_config_error;

/* The defaults of the emulated base (and a starting point for a real one). */
swath_fw_config swath_fw_default_config(void);

/* Counters of what happened, saturating. */
typedef struct {
  uint32_t wheel_cmds_applied;
  uint32_t crc_errors;
  uint32_t counter_errors; /* repeated or stale counters */
  uint32_t resyncs;        /* first frame after a silence: anchors the counter only */
  uint32_t malformed;
  uint32_t watchdog_trips;
  uint32_t rearms;         /* latches cleared: resets_button + resets_cmd */
  uint32_t rearms_refused; /* a reset while a fault input was still present */
  uint32_t resets_button;
  uint32_t resets_cmd;
  uint32_t wheel_cmds_before_ack; /* non-zero after a reset, before a zero: ignored */
  uint32_t tool_enables;          /* times the tool output switched on */
  uint32_t tool_on_ignored;       /* fresh ToolCmd{on} without a fresh off since the clear */
  uint32_t tx_failed;
} swath_fw_stats;

/* Each cyclic feedback frame's schedule. */
enum {
  SWATH_FW_TX_ENCODER = 0,
  SWATH_FW_TX_BATTERY,
  SWATH_FW_TX_CHARGER,
  SWATH_FW_TX_STATUS,
  SWATH_FW_TX_VERSION,
  SWATH_FW_TX_HEARTBEAT,
  SWATH_FW_TX_CYCLIC_COUNT
};

/* The whole firmware state; opaque to callers (use the functions below). */
typedef struct {
  swath_fw_hw hw;
  swath_fw_config cfg;
  uint32_t stop_decel_mm_s2;
  uint32_t now_ms;
  uint32_t next_tx_ms[SWATH_FW_TX_CYCLIC_COUNT];
  uint32_t last_fresh_cmd_ms;
  uint32_t last_tool_cmd_ms;
  swath_fw_inputs inputs; /* as last sampled */
  swath_fw_stats stats;
  swath_fw_counter_rx rx_wheel, rx_tool, rx_rearm, rx_host_hb;
  uint8_t tx_counter[SWATH_FW_TX_CYCLIC_COUNT];
  uint8_t tx_counter_fault;
  int16_t target_left_mm_s, target_right_mm_s;
  uint8_t booted;
  uint8_t watchdog_armed; /* drive enabled: a command was applied since boot / reset */
  uint8_t awaiting_zero;  /* after a reset: until a fresh zero WheelCmd arrives */
  uint8_t tool_primed;    /* a fresh ToolCmd{off} arrived since the request was cleared */
  uint8_t tool_request;   /* a fresh ToolCmd{on} followed it */
  uint8_t tool_out;
  uint8_t faulted;
  uint8_t latched_bits;   /* SWATH_FW_FAULT_* latching bits */
  uint8_t latched_codes;  /* bit n: swath_fw_fault_code n latched */
  uint8_t crc_recent, counter_recent;
} swath_fw_base;

/* Checks cfg and the hooks, then sets the outputs safe (wheels 0, tool off); nothing is sent
 * until the first poll. On an error fw is not usable. */
swath_fw_config_error swath_fw_init(swath_fw_base* fw, const swath_fw_config* cfg, const swath_fw_hw* hw);
/* One pass of the main loop: the boot sequence on the first call; then every received frame,
 * the inputs, the watchdog, the tool output and each feedback frame that is due. */
void swath_fw_poll(swath_fw_base* fw);
/* Samples the inputs now: a fault input latches at once, a reset press acts at once. */
void swath_fw_inputs_changed(swath_fw_base* fw);
/* Milliseconds from the last poll to the next timed task (a feedback frame, the watchdog, the
 * tool timeout): a loop may sleep this long when no frame or input arrives. */
uint32_t swath_fw_ms_to_next_task(const swath_fw_base* fw);

uint8_t swath_fw_faulted(const swath_fw_base* fw);
uint8_t swath_fw_tool_on(const swath_fw_base* fw);
/* StatusFb byte 2: the latched bits plus inputs present now and recent frame errors. */
uint8_t swath_fw_fault_bits(const swath_fw_base* fw);
swath_fw_base_state swath_fw_state(const swath_fw_base* fw);
const swath_fw_stats* swath_fw_get_stats(const swath_fw_base* fw);

#ifdef __cplusplus
}
#endif

#endif /* SWATH_FW_BASE_H */
