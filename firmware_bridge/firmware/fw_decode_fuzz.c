/* libFuzzer target: arbitrary bytes as CAN frames through every decoder of the firmware's C
 * codec, and through the firmware itself (with fault and reset inputs taken from the bytes).
 * None may crash; a frame that decodes must re-encode to the same bytes (the C codec is exact
 * integer); and the firmware's safety invariants hold after every poll: the tool is on only
 * with no fault latched and the drive enabled, and a latched fault leaves the wheels at zero. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "swath_fw_base.h"

#define ROUNDTRIP(type, dec, enc)                                                        \
  do {                                                                                   \
    type m_;                                                                             \
    uint8_t c_ = 0;                                                                      \
    swath_fw_frame g_;                                                                   \
    if (dec(f, &m_, &c_) == SWATH_FW_DECODE_OK) {                                         \
      enc(&m_, c_, &g_);                                                                 \
      if (g_.id != f->id || g_.dlc != f->dlc || memcmp(g_.data, f->data, f->dlc) != 0) { \
        __builtin_trap();                                                                \
      }                                                                                  \
    }                                                                                    \
  } while (0)

static void roundtrip_all(const swath_fw_frame* f) {
  uint8_t c = 0;
  swath_fw_frame g;
  ROUNDTRIP(swath_fw_wheel_cmd, swath_fw_decode_wheel_cmd, swath_fw_encode_wheel_cmd);
  ROUNDTRIP(swath_fw_tool_cmd, swath_fw_decode_tool_cmd, swath_fw_encode_tool_cmd);
  ROUNDTRIP(swath_fw_host_heartbeat, swath_fw_decode_host_heartbeat, swath_fw_encode_host_heartbeat);
  ROUNDTRIP(swath_fw_encoder_fb, swath_fw_decode_encoder_fb, swath_fw_encode_encoder_fb);
  ROUNDTRIP(swath_fw_battery_fb, swath_fw_decode_battery_fb, swath_fw_encode_battery_fb);
  ROUNDTRIP(swath_fw_charger_fb, swath_fw_decode_charger_fb, swath_fw_encode_charger_fb);
  ROUNDTRIP(swath_fw_status_fb, swath_fw_decode_status_fb, swath_fw_encode_status_fb);
  ROUNDTRIP(swath_fw_version_fb, swath_fw_decode_version_fb, swath_fw_encode_version_fb);
  ROUNDTRIP(swath_fw_fault_fb, swath_fw_decode_fault_fb, swath_fw_encode_fault_fb);
  ROUNDTRIP(swath_fw_base_heartbeat, swath_fw_decode_base_heartbeat, swath_fw_encode_base_heartbeat);
  if (swath_fw_decode_rearm_cmd(f, &c) == SWATH_FW_DECODE_OK) {
    swath_fw_encode_rearm_cmd(c, &g);
    if (memcmp(g.data, f->data, 3) != 0) __builtin_trap();
  }
}

/* A board whose CAN controller holds one frame at a time. */
typedef struct {
  uint32_t ms;
  swath_fw_frame rx;
  int rx_full;
  int16_t left, right;
  uint8_t tool;
  swath_fw_inputs inputs;
} board;

static uint32_t hw_millis(void* ctx) { return ((board*)ctx)->ms; }
static swath_fw_rx_result hw_can_receive(void* ctx, swath_fw_frame* out) {
  board* b = (board*)ctx;
  if (!b->rx_full) return SWATH_FW_RX_NONE;
  *out = b->rx;
  b->rx_full = 0;
  return SWATH_FW_RX_FRAME;
}
static int hw_can_send(void* ctx, const swath_fw_frame* f, uint32_t timeout_ms) {
  (void)ctx;
  (void)timeout_ms;
  if (f->dlc > 8 || f->data[0] != swath_fw_e2e_crc(f->id, f->data, f->dlc)) __builtin_trap();
  return 0;
}
static void hw_set_wheels(void* ctx, int16_t l, int16_t r, uint32_t ramp) {
  board* b = (board*)ctx;
  (void)ramp;
  b->left = l;
  b->right = r;
}
static void hw_set_tool(void* ctx, uint8_t on) { ((board*)ctx)->tool = on; }
static void hw_read_encoders(void* ctx, int32_t* l, int32_t* r) {
  *l = (int32_t)((board*)ctx)->ms;
  *r = -*l;
}
static void hw_read_inputs(void* ctx, swath_fw_inputs* out) { *out = ((board*)ctx)->inputs; }
static void hw_read_power(void* ctx, swath_fw_power* out) {
  memset(out, 0, sizeof *out);
  out->soc_permille = (uint16_t)(((board*)ctx)->ms % 1200u);
}

static void check_invariants(const swath_fw_base* fw, const board* b) {
  if (b->tool && (fw->faulted || !fw->watchdog_armed)) __builtin_trap();
  if (fw->faulted && (b->left != 0 || b->right != 0)) __builtin_trap();
  if (b->tool != fw->tool_out) __builtin_trap();
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static board b;
  static swath_fw_base fw;
  swath_fw_hw hw;
  swath_fw_config cfg = swath_fw_default_config();
  size_t i = 0;
  memset(&b, 0, sizeof b);
  hw.ctx = &b;
  hw.millis = hw_millis;
  hw.can_receive = hw_can_receive;
  hw.can_send = hw_can_send;
  hw.set_wheels = hw_set_wheels;
  hw.set_tool = hw_set_tool;
  hw.read_encoders = hw_read_encoders;
  hw.read_inputs = hw_read_inputs;
  hw.read_power = hw_read_power;
  if (swath_fw_init(&fw, &cfg, &hw) != SWATH_FW_CONFIG_OK) __builtin_trap();
  swath_fw_poll(&fw);
  /* Each record: id low, id high (bit 7 extended, bit 6 RTR, bits 4-5 input changes), dlc,
   * time step in ms, then the data bytes. */
  while (i + 4 <= size) {
    swath_fw_frame f;
    const uint8_t hi = data[i + 1];
    size_t k, n;
    memset(&f, 0, sizeof f);
    f.id = (uint32_t)(data[i] | ((hi & 0x07u) << 8));
    f.flags = (uint8_t)(((hi & 0x80u) ? SWATH_FW_FRAME_EXTENDED : 0u) | ((hi & 0x40u) ? SWATH_FW_FRAME_RTR : 0u));
    f.dlc = (uint8_t)(data[i + 2] % 10u); /* includes invalid lengths */
    b.ms += data[i + 3];
    i += 4;
    n = f.dlc > 8u ? 8u : f.dlc;
    for (k = 0; k < n && i < size; ++k) f.data[k] = data[i++];
    roundtrip_all(&f);
    b.rx = f;
    b.rx_full = 1;
    if (hi & 0x30u) { /* a fault input or the reset button changes */
      b.inputs.estop = (uint8_t)((hi >> 4) & (f.data[7] & 1u));
      b.inputs.bumper = (uint8_t)((f.data[7] >> 1) & 1u);
      b.inputs.reset_button = (uint8_t)((hi >> 5) & 1u);
      b.inputs.tilt_urad = (int32_t)((uint32_t)f.data[6] << 16) - 8000000;
      swath_fw_inputs_changed(&fw);
      check_invariants(&fw, &b);
    }
    swath_fw_poll(&fw);
    check_invariants(&fw, &b);
  }
  return 0;
}
