/* The swath base CAN protocol (../PROTOCOL.md, ../swath_base.dbc) on the base's side, in
 * freestanding C99: frame ids and periods, the E2E header (CRC-8 SAE J1850 over the data id and
 * bytes 1..dlc-1, rolling counter 0..14), encode and decode of every frame, and the receiver's
 * counter check. Integer units only (mm/s, mV, 10 mA, 0.5 %), no heap, no libc beyond string.h.
 * Decoders never trust their input: a wrong id, flags, dlc, CRC, counter or field value is an
 * error code and leaves the output untouched. */
#ifndef SWATH_FW_PROTO_H
#define SWATH_FW_PROTO_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Robot computer -> base. */
#define SWATH_FW_ID_WHEEL_CMD 0x100u
#define SWATH_FW_ID_TOOL_CMD 0x101u
#define SWATH_FW_ID_REARM_CMD 0x102u
#define SWATH_FW_ID_HOST_HEARTBEAT 0x10Fu
/* Base -> robot computer. */
#define SWATH_FW_ID_ENCODER_FB 0x180u
#define SWATH_FW_ID_BATTERY_FB 0x181u
#define SWATH_FW_ID_CHARGER_FB 0x182u
#define SWATH_FW_ID_STATUS_FB 0x183u
#define SWATH_FW_ID_VERSION_FB 0x184u
#define SWATH_FW_ID_FAULT_FB 0x185u
#define SWATH_FW_ID_BASE_HEARTBEAT 0x18Fu

/* Periods (the rate each frame is sent at, the DBC's GenMsgCycleTime). */
#define SWATH_FW_WHEEL_CMD_PERIOD_MS 50u
#define SWATH_FW_TOOL_CMD_PERIOD_MS 100u
#define SWATH_FW_HOST_HEARTBEAT_PERIOD_MS 100u
#define SWATH_FW_ENCODER_PERIOD_MS 10u
#define SWATH_FW_BATTERY_PERIOD_MS 100u
#define SWATH_FW_CHARGER_PERIOD_MS 100u
#define SWATH_FW_STATUS_PERIOD_MS 50u
#define SWATH_FW_VERSION_PERIOD_MS 1000u
#define SWATH_FW_BASE_HEARTBEAT_PERIOD_MS 100u

#define SWATH_FW_COUNTER_MODULO 15u  /* the counter runs 0..14 */
#define SWATH_FW_MAX_DELTA_COUNTER 5u /* AUTOSAR E2E P1 MaxDeltaCounter */
#define SWATH_FW_REARM_MAGIC 0x5Au

/* The protocol version this codec speaks (VersionFb bytes 5-6, the DBC's VERSION). */
#define SWATH_FW_PROTOCOL_MAJOR 1u
#define SWATH_FW_PROTOCOL_MINOR 1u

/* StatusFb byte 2. */
#define SWATH_FW_FAULT_WATCHDOG 0x01u       /* latched: command timeout */
#define SWATH_FW_FAULT_CRC_ERRORS 0x02u     /* CRC errors since the previous StatusFb */
#define SWATH_FW_FAULT_COUNTER_ERRORS 0x04u /* counter errors since the previous StatusFb */
#define SWATH_FW_FAULT_ESTOP 0x08u
#define SWATH_FW_FAULT_MOTOR 0x10u
#define SWATH_FW_FAULT_LIFT_TILT 0x20u
#define SWATH_FW_FAULT_BUMPER 0x40u
#define SWATH_FW_FAULT_BITS_DEFINED 0x7Fu
#define SWATH_FW_FAULT_BITS_LATCHING 0x79u /* watchdog, e-stop, motor, lift/tilt, bumper */

/* FaultFb byte 3: what latched (or, for a refused reset, which input refused it). */
typedef enum {
  SWATH_FW_CODE_NONE = 0,
  SWATH_FW_CODE_WATCHDOG = 1,
  SWATH_FW_CODE_ESTOP = 2,
  SWATH_FW_CODE_MOTOR = 3,
  SWATH_FW_CODE_LIFT = 4,
  SWATH_FW_CODE_TILT = 5,
  SWATH_FW_CODE_BUMPER = 6
} swath_fw_fault_code;
#define SWATH_FW_CODE_COUNT 7u

/* FaultFb byte 2. */
typedef enum {
  SWATH_FW_EVENT_LATCHED = 0,
  SWATH_FW_EVENT_CLEARED_BUTTON = 1, /* an operator reset by the base's reset input */
  SWATH_FW_EVENT_CLEARED_REARM = 2,  /* an operator reset by RearmCmd */
  SWATH_FW_EVENT_RESET_REFUSED = 3   /* a reset while a fault input is still present */
} swath_fw_fault_event;

typedef enum { SWATH_FW_HOST_STARTING = 0, SWATH_FW_HOST_RUNNING = 1, SWATH_FW_HOST_STOPPING = 2 } swath_fw_host_state;
typedef enum { SWATH_FW_BASE_BOOTING = 0, SWATH_FW_BASE_ARMED = 1, SWATH_FW_BASE_FAULTED = 2 } swath_fw_base_state;
typedef enum {
  SWATH_FW_CHARGE_NOT_CHARGING = 0,
  SWATH_FW_CHARGE_CHARGING = 1,
  SWATH_FW_CHARGE_FULL = 2,
  SWATH_FW_CHARGE_FAULT = 3
} swath_fw_charge_state;

/* A classic CAN frame as the base's controller sees it. */
#define SWATH_FW_FRAME_EXTENDED 0x01u /* 29-bit id */
#define SWATH_FW_FRAME_RTR 0x02u
#define SWATH_FW_FRAME_ERROR 0x04u
typedef struct {
  uint32_t id;
  uint8_t dlc;
  uint8_t flags; /* SWATH_FW_FRAME_* */
  uint8_t data[8];
} swath_fw_frame;

typedef enum {
  SWATH_FW_DECODE_OK = 0,
  SWATH_FW_DECODE_WRONG_ID = 1, /* not the frame this decoder reads (or an extended id) */
  SWATH_FW_DECODE_BAD_FLAGS = 2, /* RTR or error frame */
  SWATH_FW_DECODE_WRONG_DLC = 3,
  SWATH_FW_DECODE_CRC = 4,
  SWATH_FW_DECODE_COUNTER_RANGE = 5, /* 15, or reserved bits 4-7 of byte 1 set */
  SWATH_FW_DECODE_BAD_VALUE = 6      /* a field outside its defined values */
} swath_fw_decode_error;

typedef struct { int16_t left_mm_s; int16_t right_mm_s; } swath_fw_wheel_cmd;
typedef struct { uint8_t on; } swath_fw_tool_cmd;
typedef struct { uint8_t state; } swath_fw_host_heartbeat; /* swath_fw_host_state */
typedef struct { int16_t left_ticks; int16_t right_ticks; uint16_t base_time_ms; } swath_fw_encoder_fb;
typedef struct { uint16_t voltage_mv; int16_t current_10ma; uint8_t soc_half_pct; } swath_fw_battery_fb;
typedef struct { uint8_t contact; uint8_t state; } swath_fw_charger_fb; /* state: swath_fw_charge_state */
typedef struct {
  uint8_t fault_bits; /* SWATH_FW_FAULT_* */
  uint8_t faulted;    /* drive disabled until an operator reset */
  uint8_t tool_on;
  uint8_t estop_input; /* the e-stop circuit is open now */
  uint16_t crc_errors; /* saturating totals since boot */
  uint16_t counter_errors;
} swath_fw_status_fb;
typedef struct {
  uint8_t fw_major, fw_minor, fw_patch;
  uint8_t protocol_major, protocol_minor;
} swath_fw_version_fb;
typedef struct {
  uint8_t event;        /* swath_fw_fault_event */
  uint8_t code;         /* swath_fw_fault_code */
  uint8_t latched_bits; /* the latching SWATH_FW_FAULT_* bits after the event */
  uint16_t base_time_ms; /* the base clock at the event, the EncoderFb clock */
} swath_fw_fault_fb;
typedef struct { uint8_t state; } swath_fw_base_heartbeat; /* swath_fw_base_state */

/* CRC-8 SAE J1850: poly 0x1D, init 0xFF, final xor 0xFF ("123456789" -> 0x4B). */
uint8_t swath_fw_crc8(const uint8_t* bytes, size_t n);
/* The E2E CRC: over the data id (= CAN id, low byte then high byte), then data[1..dlc-1]. */
uint8_t swath_fw_e2e_crc(uint32_t id, const uint8_t* data, uint8_t dlc);

void swath_fw_encode_wheel_cmd(const swath_fw_wheel_cmd* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_tool_cmd(const swath_fw_tool_cmd* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_rearm_cmd(uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_host_heartbeat(const swath_fw_host_heartbeat* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_encoder_fb(const swath_fw_encoder_fb* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_battery_fb(const swath_fw_battery_fb* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_charger_fb(const swath_fw_charger_fb* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_status_fb(const swath_fw_status_fb* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_version_fb(const swath_fw_version_fb* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_fault_fb(const swath_fw_fault_fb* m, uint8_t counter, swath_fw_frame* out);
void swath_fw_encode_base_heartbeat(const swath_fw_base_heartbeat* m, uint8_t counter, swath_fw_frame* out);

swath_fw_decode_error swath_fw_decode_wheel_cmd(const swath_fw_frame* f, swath_fw_wheel_cmd* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_tool_cmd(const swath_fw_frame* f, swath_fw_tool_cmd* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_rearm_cmd(const swath_fw_frame* f, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_host_heartbeat(const swath_fw_frame* f, swath_fw_host_heartbeat* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_encoder_fb(const swath_fw_frame* f, swath_fw_encoder_fb* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_battery_fb(const swath_fw_frame* f, swath_fw_battery_fb* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_charger_fb(const swath_fw_frame* f, swath_fw_charger_fb* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_status_fb(const swath_fw_frame* f, swath_fw_status_fb* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_version_fb(const swath_fw_frame* f, swath_fw_version_fb* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_fault_fb(const swath_fw_frame* f, swath_fw_fault_fb* out, uint8_t* counter);
swath_fw_decode_error swath_fw_decode_base_heartbeat(const swath_fw_frame* f, swath_fw_base_heartbeat* out, uint8_t* counter);

/* Receiver side of the rolling counter, one per received id. */
typedef enum {
  SWATH_FW_COUNTER_FRESH = 0,    /* advanced by 1..MaxDeltaCounter since the last frame */
  SWATH_FW_COUNTER_RESYNC = 1,   /* first frame, or first after a silence: accepted, anchors */
  SWATH_FW_COUNTER_REPEATED = 2, /* same counter as the previous frame: rejected */
  SWATH_FW_COUNTER_STALE = 3     /* backwards or jumped too far: rejected, re-anchored */
} swath_fw_counter_verdict;

typedef struct {
  uint32_t resync_after_ms; /* a silence longer than this makes the next frame a resync */
  uint32_t last_ms;
  uint32_t lost_frames;     /* counter gaps inside accepted sequences */
  uint8_t have_last;
  uint8_t last;
} swath_fw_counter_rx;

/* resync_after_ms = MaxDeltaCounter periods for a cyclic stream; 0 for a one-off frame
 * (RearmCmd), where only an exact repeat is refused. */
void swath_fw_counter_rx_init(swath_fw_counter_rx* c, uint32_t resync_after_ms);
/* now_ms wraps (unsigned differences). */
swath_fw_counter_verdict swath_fw_counter_rx_check(swath_fw_counter_rx* c, uint8_t counter, uint32_t now_ms);
/* Sender side: returns the counter to send and advances 0, 1, ..., 14, 0, ... */
uint8_t swath_fw_counter_tx_next(uint8_t* state);

#ifdef __cplusplus
}
#endif

#endif /* SWATH_FW_PROTO_H */
