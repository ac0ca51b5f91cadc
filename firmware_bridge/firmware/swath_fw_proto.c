/* The base's frame codec and counter check (swath_fw_proto.h). */
#include "swath_fw_proto.h"

#include <string.h>

/* Bitwise CRC-8, poly 0x1D, no reflection: at most 9 bytes per frame, so no table (256 bytes
 * of flash) is needed. */
static uint8_t crc8_update(uint8_t crc, const uint8_t* p, size_t n) {
  size_t i;
  int b;
  for (i = 0; i < n; ++i) {
    crc = (uint8_t)(crc ^ p[i]);
    for (b = 0; b < 8; ++b) {
      crc = (uint8_t)((crc & 0x80u) ? (uint8_t)((uint8_t)(crc << 1) ^ 0x1Du) : (uint8_t)(crc << 1));
    }
  }
  return crc;
}

uint8_t swath_fw_crc8(const uint8_t* bytes, size_t n) {
  return (uint8_t)(crc8_update(0xFFu, bytes, n) ^ 0xFFu);
}

uint8_t swath_fw_e2e_crc(uint32_t id, const uint8_t* data, uint8_t dlc) {
  uint8_t id_bytes[2];
  uint8_t crc;
  id_bytes[0] = (uint8_t)(id & 0xFFu);
  id_bytes[1] = (uint8_t)((id >> 8) & 0xFFu);
  crc = crc8_update(0xFFu, id_bytes, 2u);
  if (dlc > 8u) dlc = 8u;
  if (dlc > 1u) crc = crc8_update(crc, data + 1, (size_t)(dlc - 1u));
  return (uint8_t)(crc ^ 0xFFu);
}

static void put_u16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}

static uint16_t get_u16(const uint8_t* p) { return (uint16_t)(p[0] | (uint16_t)(p[1] << 8)); }

/* Two's complement without implementation-defined conversions. */
static int16_t to_i16(uint16_t v) {
  return (v & 0x8000u) ? (int16_t)(-(int32_t)(uint16_t)(~v) - 1) : (int16_t)v;
}

static void begin(swath_fw_frame* f, uint32_t id, uint8_t dlc) {
  memset(f, 0, sizeof *f);
  f->id = id;
  f->dlc = dlc;
}

static void finish(swath_fw_frame* f, uint8_t counter) {
  f->data[1] = (uint8_t)(counter % SWATH_FW_COUNTER_MODULO);
  f->data[0] = swath_fw_e2e_crc(f->id, f->data, f->dlc);
}

/* Everything but the payload values: flags, id, dlc, CRC, counter byte. */
static swath_fw_decode_error check_header(const swath_fw_frame* f, uint32_t id, uint8_t dlc, uint8_t* counter) {
  uint8_t c;
  if (f->flags & (SWATH_FW_FRAME_RTR | SWATH_FW_FRAME_ERROR)) return SWATH_FW_DECODE_BAD_FLAGS;
  if ((f->flags & SWATH_FW_FRAME_EXTENDED) || f->id != id) return SWATH_FW_DECODE_WRONG_ID;
  if (f->dlc != dlc) return SWATH_FW_DECODE_WRONG_DLC;
  if (swath_fw_e2e_crc(id, f->data, dlc) != f->data[0]) return SWATH_FW_DECODE_CRC;
  c = f->data[1];
  if ((c & 0xF0u) != 0u || c >= SWATH_FW_COUNTER_MODULO) return SWATH_FW_DECODE_COUNTER_RANGE;
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

/* ---- encode ---------------------------------------------------------------------------- */

void swath_fw_encode_wheel_cmd(const swath_fw_wheel_cmd* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_WHEEL_CMD, 6u);
  put_u16(out->data + 2, (uint16_t)m->left_mm_s);
  put_u16(out->data + 4, (uint16_t)m->right_mm_s);
  finish(out, counter);
}

void swath_fw_encode_tool_cmd(const swath_fw_tool_cmd* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_TOOL_CMD, 3u);
  out->data[2] = m->on ? 1u : 0u;
  finish(out, counter);
}

void swath_fw_encode_rearm_cmd(uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_REARM_CMD, 3u);
  out->data[2] = SWATH_FW_REARM_MAGIC;
  finish(out, counter);
}

void swath_fw_encode_host_heartbeat(const swath_fw_host_heartbeat* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_HOST_HEARTBEAT, 3u);
  out->data[2] = m->state;
  finish(out, counter);
}

void swath_fw_encode_encoder_fb(const swath_fw_encoder_fb* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_ENCODER_FB, 8u);
  put_u16(out->data + 2, (uint16_t)m->left_ticks);
  put_u16(out->data + 4, (uint16_t)m->right_ticks);
  put_u16(out->data + 6, m->base_time_ms);
  finish(out, counter);
}

void swath_fw_encode_battery_fb(const swath_fw_battery_fb* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_BATTERY_FB, 7u);
  put_u16(out->data + 2, m->voltage_mv);
  put_u16(out->data + 4, (uint16_t)m->current_10ma);
  out->data[6] = m->soc_half_pct > 200u ? 200u : m->soc_half_pct;
  finish(out, counter);
}

void swath_fw_encode_charger_fb(const swath_fw_charger_fb* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_CHARGER_FB, 4u);
  out->data[2] = m->contact ? 1u : 0u;
  out->data[3] = m->state > SWATH_FW_CHARGE_FAULT ? (uint8_t)SWATH_FW_CHARGE_FAULT : m->state;
  finish(out, counter);
}

void swath_fw_encode_status_fb(const swath_fw_status_fb* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_STATUS_FB, 8u);
  out->data[2] = (uint8_t)(m->fault_bits & SWATH_FW_FAULT_BITS_DEFINED);
  out->data[3] = (uint8_t)((m->faulted ? 1u : 0u) | (m->tool_on ? 2u : 0u) | (m->estop_input ? 4u : 0u));
  put_u16(out->data + 4, m->crc_errors);
  put_u16(out->data + 6, m->counter_errors);
  finish(out, counter);
}

void swath_fw_encode_version_fb(const swath_fw_version_fb* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_VERSION_FB, 7u);
  out->data[2] = m->fw_major;
  out->data[3] = m->fw_minor;
  out->data[4] = m->fw_patch;
  out->data[5] = m->protocol_major;
  out->data[6] = m->protocol_minor;
  finish(out, counter);
}

void swath_fw_encode_fault_fb(const swath_fw_fault_fb* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_FAULT_FB, 7u);
  out->data[2] = m->event;
  out->data[3] = m->code;
  out->data[4] = (uint8_t)(m->latched_bits & SWATH_FW_FAULT_BITS_LATCHING);
  put_u16(out->data + 5, m->base_time_ms);
  finish(out, counter);
}

void swath_fw_encode_base_heartbeat(const swath_fw_base_heartbeat* m, uint8_t counter, swath_fw_frame* out) {
  begin(out, SWATH_FW_ID_BASE_HEARTBEAT, 3u);
  out->data[2] = m->state;
  finish(out, counter);
}

/* ---- decode ---------------------------------------------------------------------------- */

swath_fw_decode_error swath_fw_decode_wheel_cmd(const swath_fw_frame* f, swath_fw_wheel_cmd* out, uint8_t* counter) {
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_WHEEL_CMD, 6u, counter);
  if (e != SWATH_FW_DECODE_OK) return e;
  out->left_mm_s = to_i16(get_u16(f->data + 2));
  out->right_mm_s = to_i16(get_u16(f->data + 4));
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_tool_cmd(const swath_fw_frame* f, swath_fw_tool_cmd* out, uint8_t* counter) {
  uint8_t c = 0;
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_TOOL_CMD, 3u, &c);
  if (e != SWATH_FW_DECODE_OK) return e;
  if (f->data[2] > 1u) return SWATH_FW_DECODE_BAD_VALUE;
  out->on = f->data[2];
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_rearm_cmd(const swath_fw_frame* f, uint8_t* counter) {
  uint8_t c = 0;
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_REARM_CMD, 3u, &c);
  if (e != SWATH_FW_DECODE_OK) return e;
  if (f->data[2] != SWATH_FW_REARM_MAGIC) return SWATH_FW_DECODE_BAD_VALUE;
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_host_heartbeat(const swath_fw_frame* f, swath_fw_host_heartbeat* out,
                                                     uint8_t* counter) {
  uint8_t c = 0;
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_HOST_HEARTBEAT, 3u, &c);
  if (e != SWATH_FW_DECODE_OK) return e;
  if (f->data[2] > SWATH_FW_HOST_STOPPING) return SWATH_FW_DECODE_BAD_VALUE;
  out->state = f->data[2];
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_encoder_fb(const swath_fw_frame* f, swath_fw_encoder_fb* out, uint8_t* counter) {
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_ENCODER_FB, 8u, counter);
  if (e != SWATH_FW_DECODE_OK) return e;
  out->left_ticks = to_i16(get_u16(f->data + 2));
  out->right_ticks = to_i16(get_u16(f->data + 4));
  out->base_time_ms = get_u16(f->data + 6);
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_battery_fb(const swath_fw_frame* f, swath_fw_battery_fb* out, uint8_t* counter) {
  uint8_t c = 0;
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_BATTERY_FB, 7u, &c);
  if (e != SWATH_FW_DECODE_OK) return e;
  if (f->data[6] > 200u) return SWATH_FW_DECODE_BAD_VALUE;
  out->voltage_mv = get_u16(f->data + 2);
  out->current_10ma = to_i16(get_u16(f->data + 4));
  out->soc_half_pct = f->data[6];
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_charger_fb(const swath_fw_frame* f, swath_fw_charger_fb* out, uint8_t* counter) {
  uint8_t c = 0;
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_CHARGER_FB, 4u, &c);
  if (e != SWATH_FW_DECODE_OK) return e;
  if (f->data[2] > 1u || f->data[3] > SWATH_FW_CHARGE_FAULT) return SWATH_FW_DECODE_BAD_VALUE;
  out->contact = f->data[2];
  out->state = f->data[3];
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_status_fb(const swath_fw_frame* f, swath_fw_status_fb* out, uint8_t* counter) {
  uint8_t c = 0;
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_STATUS_FB, 8u, &c);
  if (e != SWATH_FW_DECODE_OK) return e;
  if ((f->data[2] & (uint8_t)~SWATH_FW_FAULT_BITS_DEFINED) != 0u || (f->data[3] & 0xF8u) != 0u) {
    return SWATH_FW_DECODE_BAD_VALUE;
  }
  out->fault_bits = f->data[2];
  out->faulted = (uint8_t)(f->data[3] & 1u);
  out->tool_on = (uint8_t)((f->data[3] >> 1) & 1u);
  out->estop_input = (uint8_t)((f->data[3] >> 2) & 1u);
  out->crc_errors = get_u16(f->data + 4);
  out->counter_errors = get_u16(f->data + 6);
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_version_fb(const swath_fw_frame* f, swath_fw_version_fb* out, uint8_t* counter) {
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_VERSION_FB, 7u, counter);
  if (e != SWATH_FW_DECODE_OK) return e;
  out->fw_major = f->data[2];
  out->fw_minor = f->data[3];
  out->fw_patch = f->data[4];
  out->protocol_major = f->data[5];
  out->protocol_minor = f->data[6];
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_fault_fb(const swath_fw_frame* f, swath_fw_fault_fb* out, uint8_t* counter) {
  uint8_t c = 0;
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_FAULT_FB, 7u, &c);
  if (e != SWATH_FW_DECODE_OK) return e;
  if (f->data[2] > SWATH_FW_EVENT_RESET_REFUSED || f->data[3] >= SWATH_FW_CODE_COUNT ||
      (f->data[4] & (uint8_t)~SWATH_FW_FAULT_BITS_LATCHING) != 0u) {
    return SWATH_FW_DECODE_BAD_VALUE;
  }
  out->event = f->data[2];
  out->code = f->data[3];
  out->latched_bits = f->data[4];
  out->base_time_ms = get_u16(f->data + 5);
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

swath_fw_decode_error swath_fw_decode_base_heartbeat(const swath_fw_frame* f, swath_fw_base_heartbeat* out,
                                                     uint8_t* counter) {
  uint8_t c = 0;
  const swath_fw_decode_error e = check_header(f, SWATH_FW_ID_BASE_HEARTBEAT, 3u, &c);
  if (e != SWATH_FW_DECODE_OK) return e;
  if (f->data[2] > SWATH_FW_BASE_FAULTED) return SWATH_FW_DECODE_BAD_VALUE;
  out->state = f->data[2];
  *counter = c;
  return SWATH_FW_DECODE_OK;
}

/* ---- counters -------------------------------------------------------------------------- */

void swath_fw_counter_rx_init(swath_fw_counter_rx* c, uint32_t resync_after_ms) {
  memset(c, 0, sizeof *c);
  c->resync_after_ms = resync_after_ms;
}

swath_fw_counter_verdict swath_fw_counter_rx_check(swath_fw_counter_rx* c, uint8_t counter, uint32_t now_ms) {
  const int first = !c->have_last;
  const int gap = !first && (uint32_t)(now_ms - c->last_ms) > c->resync_after_ms;
  const uint8_t prev = c->last;
  uint32_t delta;
  c->last_ms = now_ms;
  if (!first && counter == prev) return SWATH_FW_COUNTER_REPEATED;
  c->last = counter;
  c->have_last = 1u;
  if (first || gap) return SWATH_FW_COUNTER_RESYNC;
  delta = ((uint32_t)counter + SWATH_FW_COUNTER_MODULO - prev) % SWATH_FW_COUNTER_MODULO;
  if (delta > SWATH_FW_MAX_DELTA_COUNTER) return SWATH_FW_COUNTER_STALE;
  c->lost_frames += delta - 1u;
  return SWATH_FW_COUNTER_FRESH;
}

uint8_t swath_fw_counter_tx_next(uint8_t* state) {
  const uint8_t c = (uint8_t)(*state % SWATH_FW_COUNTER_MODULO);
  *state = (uint8_t)((c + 1u) % SWATH_FW_COUNTER_MODULO);
  return c;
}
