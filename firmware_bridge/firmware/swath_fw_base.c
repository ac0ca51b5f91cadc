/* The base firmware's logic (swath_fw_base.h): E2E checks of host frames, the command
 * watchdog, the fault latches and the operator reset, the blade interlock, telemetry and the
 * boot sequence. */
#include "swath_fw_base.h"

#include <string.h>

#define HALF_PI_URAD 1570796 /* pi/2 rad, rounded down */

static void count(uint32_t* c) {
  if (*c != UINT32_MAX) ++*c;
}

static uint16_t sat16(uint32_t v) { return v > 0xFFFFu ? (uint16_t)0xFFFFu : (uint16_t)v; }

/* The low 16 bits of a running count as the wire's two's complement field. */
static int16_t wrap16(int32_t v) {
  const uint16_t u = (uint16_t)((uint32_t)v & 0xFFFFu);
  return (u & 0x8000u) ? (int16_t)(-(int32_t)(uint16_t)(~u) - 1) : (int16_t)u;
}

/* Signed time from now to t on the wrapping clock. */
static int32_t ms_until(uint32_t t, uint32_t now) {
  const uint32_t d = t - now;
  return (d & 0x80000000u) ? -(int32_t)(~d) - 1 : (int32_t)d;
}

static int16_t clamp_speed(int16_t v, uint32_t max_mm_s) {
  const int32_t m = (int32_t)max_mm_s;
  if (v > m) return (int16_t)m;
  if (v < -m) return (int16_t)(-m);
  return v;
}

swath_fw_config swath_fw_default_config(void) {
  swath_fw_config c;
  c.watchdog_timeout_ms = 200u;
  c.watchdog_stop_ms = 250u;
  c.tool_timeout_ms = 500u;
  c.max_wheel_speed_mm_s = 1500u;
  c.accel_mm_s2 = 1500u;
  c.max_tilt_urad = 523599; /* 30 deg */
  return c;
}

static swath_fw_config_error check_config(const swath_fw_config* c, const swath_fw_hw* hw) {
  const uint32_t resync_ms = SWATH_FW_MAX_DELTA_COUNTER * SWATH_FW_WHEEL_CMD_PERIOD_MS;
  if (c->watchdog_timeout_ms == 0u || c->watchdog_timeout_ms >= resync_ms) return SWATH_FW_CONFIG_WATCHDOG;
  if (c->watchdog_stop_ms == 0u || c->tool_timeout_ms == 0u) return SWATH_FW_CONFIG_TIMES;
  if (c->max_tilt_urad <= 0 || c->max_tilt_urad > HALF_PI_URAD) return SWATH_FW_CONFIG_TILT;
  if (c->max_wheel_speed_mm_s == 0u || c->max_wheel_speed_mm_s > 32767u || c->accel_mm_s2 == 0u) {
    return SWATH_FW_CONFIG_SPEED;
  }
  if (!hw->millis || !hw->can_receive || !hw->can_send || !hw->set_wheels || !hw->set_tool ||
      !hw->read_encoders || !hw->read_inputs || !hw->read_power) {
    return SWATH_FW_CONFIG_HW;
  }
  return SWATH_FW_CONFIG_OK;
}

/* ---- outputs --------------------------------------------------------------------------- */

static void send(swath_fw_base* fw, const swath_fw_frame* f, uint32_t timeout_ms) {
  if (fw->hw.can_send(fw->hw.ctx, f, timeout_ms) != 0) count(&fw->stats.tx_failed);
}

static void drive(swath_fw_base* fw, int16_t left_mm_s, int16_t right_mm_s, uint32_t ramp_mm_s2) {
  fw->target_left_mm_s = left_mm_s;
  fw->target_right_mm_s = right_mm_s;
  fw->hw.set_wheels(fw->hw.ctx, left_mm_s, right_mm_s, ramp_mm_s2);
}

static void set_tool_output(swath_fw_base* fw, uint8_t on) {
  if (on == fw->tool_out) return;
  if (on) count(&fw->stats.tool_enables);
  fw->tool_out = on;
  fw->hw.set_tool(fw->hw.ctx, on);
}

static void send_status(swath_fw_base* fw) {
  swath_fw_status_fb s;
  swath_fw_frame f;
  s.fault_bits = swath_fw_fault_bits(fw);
  s.faulted = fw->faulted;
  s.tool_on = fw->tool_out;
  s.estop_input = fw->inputs.estop ? 1u : 0u;
  s.crc_errors = sat16(fw->stats.crc_errors);
  s.counter_errors = sat16(fw->stats.counter_errors);
  swath_fw_encode_status_fb(&s, swath_fw_counter_tx_next(&fw->tx_counter[SWATH_FW_TX_STATUS]), &f);
  send(fw, &f, SWATH_FW_STATUS_PERIOD_MS);
  fw->crc_recent = 0u;
  fw->counter_recent = 0u;
}

static void send_fault(swath_fw_base* fw, swath_fw_fault_event event, swath_fw_fault_code code) {
  swath_fw_fault_fb m;
  swath_fw_frame f;
  m.event = (uint8_t)event;
  m.code = (uint8_t)code;
  m.latched_bits = fw->latched_bits;
  m.base_time_ms = (uint16_t)(fw->now_ms & 0xFFFFu);
  swath_fw_encode_fault_fb(&m, swath_fw_counter_tx_next(&fw->tx_counter_fault), &f);
  send(fw, &f, SWATH_FW_STATUS_PERIOD_MS);
}

/* ---- latches and the operator reset ---------------------------------------------------- */

static uint8_t status_bit(swath_fw_fault_code code) {
  switch (code) {
    case SWATH_FW_CODE_WATCHDOG: return SWATH_FW_FAULT_WATCHDOG;
    case SWATH_FW_CODE_ESTOP: return SWATH_FW_FAULT_ESTOP;
    case SWATH_FW_CODE_MOTOR: return SWATH_FW_FAULT_MOTOR;
    case SWATH_FW_CODE_LIFT:
    case SWATH_FW_CODE_TILT: return SWATH_FW_FAULT_LIFT_TILT;
    case SWATH_FW_CODE_BUMPER: return SWATH_FW_FAULT_BUMPER;
    case SWATH_FW_CODE_NONE: break;
  }
  return 0u;
}

static void clear_tool_request(swath_fw_base* fw) {
  fw->tool_primed = 0u;
  fw->tool_request = 0u;
}

/* Stops the wheels at the stop deceleration and the tool at once; a new cause is reported at
 * once (StatusFb and FaultFb), not at the next period. */
static void latch(swath_fw_base* fw, swath_fw_fault_code code) {
  const uint8_t code_bit = (uint8_t)(1u << (unsigned)code);
  if ((fw->latched_codes & code_bit) != 0u) return; /* already latched: nothing changes */
  if (!fw->faulted && code == SWATH_FW_CODE_WATCHDOG) count(&fw->stats.watchdog_trips);
  fw->faulted = 1u;
  fw->latched_bits = (uint8_t)(fw->latched_bits | status_bit(code));
  fw->latched_codes = (uint8_t)(fw->latched_codes | code_bit);
  drive(fw, 0, 0, fw->stop_decel_mm_s2);
  set_tool_output(fw, 0u);
  clear_tool_request(fw);
  send_status(fw);
  send_fault(fw, SWATH_FW_EVENT_LATCHED, code);
}

static uint8_t tilted(const swath_fw_base* fw) {
  const int32_t t = fw->inputs.tilt_urad;
  const uint32_t mag = t < 0 ? (uint32_t)(-(t + 1)) + 1u : (uint32_t)t;
  return mag > (uint32_t)fw->cfg.max_tilt_urad ? 1u : 0u;
}

/* The first fault input present now, or SWATH_FW_CODE_NONE. */
static swath_fw_fault_code input_present(const swath_fw_base* fw) {
  if (fw->inputs.estop) return SWATH_FW_CODE_ESTOP;
  if (fw->inputs.motor_fault) return SWATH_FW_CODE_MOTOR;
  if (fw->inputs.lift) return SWATH_FW_CODE_LIFT;
  if (tilted(fw)) return SWATH_FW_CODE_TILT;
  if (fw->inputs.bumper) return SWATH_FW_CODE_BUMPER;
  return SWATH_FW_CODE_NONE;
}

static void latch_inputs(swath_fw_base* fw) {
  if (fw->inputs.estop) latch(fw, SWATH_FW_CODE_ESTOP);
  if (fw->inputs.motor_fault) latch(fw, SWATH_FW_CODE_MOTOR);
  if (fw->inputs.lift) latch(fw, SWATH_FW_CODE_LIFT);
  if (tilted(fw)) latch(fw, SWATH_FW_CODE_TILT);
  if (fw->inputs.bumper) latch(fw, SWATH_FW_CODE_BUMPER);
}

/* The operator's reset, the same rule for the button and RearmCmd. It starts nothing: the
 * drive waits for a fresh zero command, the tool for a new off -> on. */
static void operator_reset(swath_fw_base* fw, swath_fw_fault_event cleared_by) {
  const swath_fw_fault_code present = input_present(fw);
  if (!fw->faulted) return; /* nothing latched, nothing to clear */
  if (present != SWATH_FW_CODE_NONE) {
    count(&fw->stats.rearms_refused);
    send_fault(fw, SWATH_FW_EVENT_RESET_REFUSED, present);
    return;
  }
  fw->faulted = 0u;
  fw->latched_bits = 0u;
  fw->latched_codes = 0u;
  fw->watchdog_armed = 0u; /* armed again by the first applied command */
  fw->awaiting_zero = 1u;
  drive(fw, 0, 0, fw->cfg.accel_mm_s2);
  clear_tool_request(fw);
  count(&fw->stats.rearms);
  count(cleared_by == SWATH_FW_EVENT_CLEARED_BUTTON ? &fw->stats.resets_button : &fw->stats.resets_cmd);
  send_status(fw);
  send_fault(fw, cleared_by, SWATH_FW_CODE_NONE);
}

static void sample_inputs(swath_fw_base* fw) {
  const uint8_t was_pressed = fw->inputs.reset_button;
  fw->hw.read_inputs(fw->hw.ctx, &fw->inputs);
  latch_inputs(fw);
  if (fw->inputs.reset_button && !was_pressed) operator_reset(fw, SWATH_FW_EVENT_CLEARED_BUTTON);
}

/* ---- host frames ----------------------------------------------------------------------- */

static void on_wheel_cmd(swath_fw_base* fw, const swath_fw_wheel_cmd* m, swath_fw_counter_verdict v) {
  /* After a silence the counter cannot prove freshness: the frame only re-anchors it. */
  if (v != SWATH_FW_COUNTER_FRESH || fw->faulted) return;
  if (fw->awaiting_zero) {
    if (m->left_mm_s != 0 || m->right_mm_s != 0) {
      count(&fw->stats.wheel_cmds_before_ack); /* the host has not acknowledged the stop */
      return;
    }
    fw->awaiting_zero = 0u;
  }
  drive(fw, clamp_speed(m->left_mm_s, fw->cfg.max_wheel_speed_mm_s),
        clamp_speed(m->right_mm_s, fw->cfg.max_wheel_speed_mm_s), fw->cfg.accel_mm_s2);
  fw->last_fresh_cmd_ms = fw->now_ms;
  fw->watchdog_armed = 1u;
  count(&fw->stats.wheel_cmds_applied);
}

static void on_tool_cmd(swath_fw_base* fw, const swath_fw_tool_cmd* m, swath_fw_counter_verdict v) {
  /* A resync frame cannot prove it is new: it may be a stored "on" from before a silence. */
  if (v != SWATH_FW_COUNTER_FRESH) {
    clear_tool_request(fw);
    return;
  }
  if (fw->faulted) return; /* checked and counted; the reset clears the request anyway */
  if (!m->on) {
    fw->tool_primed = 1u;
    fw->tool_request = 0u;
    return;
  }
  if (!fw->tool_primed) {
    count(&fw->stats.tool_on_ignored); /* "on" without a fresh "off" since the clear */
    return;
  }
  fw->tool_request = 1u;
  fw->last_tool_cmd_ms = fw->now_ms;
}

static void on_host_heartbeat(swath_fw_base* fw, const swath_fw_host_heartbeat* m, swath_fw_counter_verdict v) {
  /* A host (re)starting or back after a silence: whatever it asked for before is void. */
  if (v == SWATH_FW_COUNTER_RESYNC || m->state == SWATH_FW_HOST_STARTING) clear_tool_request(fw);
}

/* Decodes one host frame; returns its counter check's receiver, or 0 for a frame not ours. */
typedef struct {
  swath_fw_decode_error error;
  swath_fw_counter_rx* rx;
  uint8_t counter;
  swath_fw_wheel_cmd wheel;
  swath_fw_tool_cmd tool;
  swath_fw_host_heartbeat hb;
} decoded_cmd;

static int decode_host_frame(swath_fw_base* fw, const swath_fw_frame* f, decoded_cmd* d) {
  if (f->flags != 0u) return 0; /* extended, RTR or error frames: other nodes' traffic */
  switch (f->id) {
    case SWATH_FW_ID_WHEEL_CMD:
      d->error = swath_fw_decode_wheel_cmd(f, &d->wheel, &d->counter);
      d->rx = &fw->rx_wheel;
      return 1;
    case SWATH_FW_ID_TOOL_CMD:
      d->error = swath_fw_decode_tool_cmd(f, &d->tool, &d->counter);
      d->rx = &fw->rx_tool;
      return 1;
    case SWATH_FW_ID_REARM_CMD:
      d->error = swath_fw_decode_rearm_cmd(f, &d->counter);
      d->rx = &fw->rx_rearm;
      return 1;
    case SWATH_FW_ID_HOST_HEARTBEAT:
      d->error = swath_fw_decode_host_heartbeat(f, &d->hb, &d->counter);
      d->rx = &fw->rx_host_hb;
      return 1;
    default: return 0; /* a real bus carries other nodes' frames */
  }
}

static void handle_frame(swath_fw_base* fw, const swath_fw_frame* f) {
  decoded_cmd d;
  swath_fw_counter_verdict v;
  memset(&d, 0, sizeof d);
  if (!decode_host_frame(fw, f, &d)) return;
  if (d.error == SWATH_FW_DECODE_CRC) {
    count(&fw->stats.crc_errors);
    fw->crc_recent = 1u;
    return;
  }
  if (d.error != SWATH_FW_DECODE_OK) {
    count(&fw->stats.malformed);
    return;
  }
  v = swath_fw_counter_rx_check(d.rx, d.counter, fw->now_ms);
  if (v == SWATH_FW_COUNTER_REPEATED || v == SWATH_FW_COUNTER_STALE) {
    count(&fw->stats.counter_errors);
    fw->counter_recent = 1u;
    if (f->id == SWATH_FW_ID_TOOL_CMD && v == SWATH_FW_COUNTER_STALE) clear_tool_request(fw);
    return;
  }
  if (v == SWATH_FW_COUNTER_RESYNC) count(&fw->stats.resyncs);
  switch (f->id) {
    case SWATH_FW_ID_WHEEL_CMD: on_wheel_cmd(fw, &d.wheel, v); break;
    case SWATH_FW_ID_TOOL_CMD: on_tool_cmd(fw, &d.tool, v); break;
    case SWATH_FW_ID_REARM_CMD: operator_reset(fw, SWATH_FW_EVENT_CLEARED_REARM); break;
    default: on_host_heartbeat(fw, &d.hb, v); break; /* liveness only: not the watchdog */
  }
}

static void drain(swath_fw_base* fw) {
  uint32_t i;
  swath_fw_frame f;
  for (i = 0; i < SWATH_FW_MAX_RX_PER_POLL; ++i) {
    const swath_fw_rx_result r = fw->hw.can_receive(fw->hw.ctx, &f);
    if (r == SWATH_FW_RX_NONE) break;
    if (r == SWATH_FW_RX_FRAME) handle_frame(fw, &f);
  }
}

/* ---- feedback -------------------------------------------------------------------------- */

/* Whether schedule i is due; advances it by one period (from now after a stall, so missed
 * frames are not sent in a burst). */
static int due(swath_fw_base* fw, int i, uint32_t period_ms) {
  if (ms_until(fw->next_tx_ms[i], fw->now_ms) > 0) return 0;
  fw->next_tx_ms[i] += period_ms;
  if (ms_until(fw->next_tx_ms[i], fw->now_ms) <= 0) fw->next_tx_ms[i] = fw->now_ms + period_ms;
  return 1;
}

static uint8_t next_counter(swath_fw_base* fw, int i) { return swath_fw_counter_tx_next(&fw->tx_counter[i]); }

static void send_encoders(swath_fw_base* fw) {
  int32_t left = 0, right = 0;
  swath_fw_encoder_fb m;
  swath_fw_frame f;
  fw->hw.read_encoders(fw->hw.ctx, &left, &right);
  m.left_ticks = wrap16(left);
  m.right_ticks = wrap16(right);
  m.base_time_ms = (uint16_t)(fw->now_ms & 0xFFFFu);
  swath_fw_encode_encoder_fb(&m, next_counter(fw, SWATH_FW_TX_ENCODER), &f);
  send(fw, &f, SWATH_FW_ENCODER_PERIOD_MS);
}

/* x / 10 rounded half away from zero, saturated to int16. */
static int16_t ma_to_10ma(int32_t ma) {
  if (ma >= 327670) return 32767;
  if (ma <= -327680) return -32768;
  return (int16_t)((ma >= 0 ? ma + 5 : ma - 5) / 10);
}

static void send_power(swath_fw_base* fw, int battery, int charger) {
  swath_fw_power p;
  swath_fw_frame f;
  memset(&p, 0, sizeof p);
  fw->hw.read_power(fw->hw.ctx, &p);
  if (battery) {
    swath_fw_battery_fb b;
    const uint32_t soc = (uint32_t)(p.soc_permille > 1000u ? 1000u : p.soc_permille);
    b.voltage_mv = p.voltage_mv;
    b.current_10ma = ma_to_10ma(p.current_ma);
    b.soc_half_pct = (uint8_t)((soc + 2u) / 5u);
    swath_fw_encode_battery_fb(&b, next_counter(fw, SWATH_FW_TX_BATTERY), &f);
    send(fw, &f, SWATH_FW_BATTERY_PERIOD_MS);
  }
  if (charger) {
    swath_fw_charger_fb c;
    c.contact = fw->inputs.charger_contact ? 1u : 0u;
    c.state = p.charge_state;
    swath_fw_encode_charger_fb(&c, next_counter(fw, SWATH_FW_TX_CHARGER), &f);
    send(fw, &f, SWATH_FW_CHARGER_PERIOD_MS);
  }
}

static void send_version(swath_fw_base* fw) {
  swath_fw_version_fb m;
  swath_fw_frame f;
  m.fw_major = SWATH_FW_VERSION_MAJOR;
  m.fw_minor = SWATH_FW_VERSION_MINOR;
  m.fw_patch = SWATH_FW_VERSION_PATCH;
  m.protocol_major = SWATH_FW_PROTOCOL_MAJOR;
  m.protocol_minor = SWATH_FW_PROTOCOL_MINOR;
  swath_fw_encode_version_fb(&m, next_counter(fw, SWATH_FW_TX_VERSION), &f);
  send(fw, &f, SWATH_FW_VERSION_PERIOD_MS);
}

static void send_heartbeat(swath_fw_base* fw) {
  swath_fw_base_heartbeat m;
  swath_fw_frame f;
  m.state = (uint8_t)swath_fw_state(fw);
  swath_fw_encode_base_heartbeat(&m, next_counter(fw, SWATH_FW_TX_HEARTBEAT), &f);
  send(fw, &f, SWATH_FW_BASE_HEARTBEAT_PERIOD_MS);
}

/* ---- the main loop --------------------------------------------------------------------- */

/* Power-up: the inputs as they are (a fault present at boot latches; a reset button held at
 * boot is no press), the version and a `booting` heartbeat first, then the schedules. */
static void boot(swath_fw_base* fw) {
  int i;
  for (i = 0; i < SWATH_FW_TX_CYCLIC_COUNT; ++i) fw->next_tx_ms[i] = fw->now_ms;
  fw->hw.read_inputs(fw->hw.ctx, &fw->inputs);
  latch_inputs(fw);
  (void)due(fw, SWATH_FW_TX_VERSION, SWATH_FW_VERSION_PERIOD_MS);
  send_version(fw);
  (void)due(fw, SWATH_FW_TX_HEARTBEAT, SWATH_FW_BASE_HEARTBEAT_PERIOD_MS);
  send_heartbeat(fw); /* still booting */
  fw->booted = 1u;
}

static void update_tool_output(swath_fw_base* fw) {
  if (fw->tool_request && (uint32_t)(fw->now_ms - fw->last_tool_cmd_ms) > fw->cfg.tool_timeout_ms) {
    clear_tool_request(fw);
  }
  set_tool_output(fw, (!fw->faulted && fw->watchdog_armed && fw->tool_request) ? 1u : 0u);
}

static void run_timers(swath_fw_base* fw) {
  if (fw->watchdog_armed && !fw->faulted &&
      (uint32_t)(fw->now_ms - fw->last_fresh_cmd_ms) >= fw->cfg.watchdog_timeout_ms) {
    latch(fw, SWATH_FW_CODE_WATCHDOG);
  }
  update_tool_output(fw);
  if (due(fw, SWATH_FW_TX_ENCODER, SWATH_FW_ENCODER_PERIOD_MS)) send_encoders(fw);
  {
    const int battery = due(fw, SWATH_FW_TX_BATTERY, SWATH_FW_BATTERY_PERIOD_MS);
    const int charger = due(fw, SWATH_FW_TX_CHARGER, SWATH_FW_CHARGER_PERIOD_MS);
    if (battery || charger) send_power(fw, battery, charger);
  }
  if (due(fw, SWATH_FW_TX_STATUS, SWATH_FW_STATUS_PERIOD_MS)) send_status(fw);
  if (due(fw, SWATH_FW_TX_VERSION, SWATH_FW_VERSION_PERIOD_MS)) send_version(fw);
  if (due(fw, SWATH_FW_TX_HEARTBEAT, SWATH_FW_BASE_HEARTBEAT_PERIOD_MS)) send_heartbeat(fw);
}

swath_fw_config_error swath_fw_init(swath_fw_base* fw, const swath_fw_config* cfg, const swath_fw_hw* hw) {
  const swath_fw_config_error e = check_config(cfg, hw);
  uint32_t decel;
  memset(fw, 0, sizeof *fw);
  if (e != SWATH_FW_CONFIG_OK) return e;
  fw->hw = *hw;
  fw->cfg = *cfg;
  /* Fast enough to stop from the top speed within watchdog_stop_ms, never below the
   * acceleration limit. */
  decel = (cfg->max_wheel_speed_mm_s * 1000u + cfg->watchdog_stop_ms - 1u) / cfg->watchdog_stop_ms;
  fw->stop_decel_mm_s2 = decel > cfg->accel_mm_s2 ? decel : cfg->accel_mm_s2;
  swath_fw_counter_rx_init(&fw->rx_wheel, SWATH_FW_MAX_DELTA_COUNTER * SWATH_FW_WHEEL_CMD_PERIOD_MS);
  swath_fw_counter_rx_init(&fw->rx_tool, SWATH_FW_MAX_DELTA_COUNTER * SWATH_FW_TOOL_CMD_PERIOD_MS);
  swath_fw_counter_rx_init(&fw->rx_rearm, 0u); /* a one-off: only an exact repeat is refused */
  swath_fw_counter_rx_init(&fw->rx_host_hb, SWATH_FW_MAX_DELTA_COUNTER * SWATH_FW_HOST_HEARTBEAT_PERIOD_MS);
  fw->now_ms = fw->hw.millis(fw->hw.ctx);
  drive(fw, 0, 0, fw->cfg.accel_mm_s2);
  fw->hw.set_tool(fw->hw.ctx, 0u);
  return SWATH_FW_CONFIG_OK;
}

void swath_fw_poll(swath_fw_base* fw) {
  fw->now_ms = fw->hw.millis(fw->hw.ctx);
  if (!fw->booted) {
    boot(fw);
  } else {
    sample_inputs(fw);
  }
  drain(fw);
  run_timers(fw);
}

void swath_fw_inputs_changed(swath_fw_base* fw) {
  fw->now_ms = fw->hw.millis(fw->hw.ctx);
  sample_inputs(fw);
}

static void earlier(uint32_t* best, int32_t d) {
  const uint32_t u = d < 0 ? 0u : (uint32_t)d;
  if (u < *best) *best = u;
}

uint32_t swath_fw_ms_to_next_task(const swath_fw_base* fw) {
  uint32_t best = UINT32_MAX;
  int i;
  if (!fw->booted) return 0u;
  for (i = 0; i < SWATH_FW_TX_CYCLIC_COUNT; ++i) earlier(&best, ms_until(fw->next_tx_ms[i], fw->now_ms));
  if (fw->watchdog_armed && !fw->faulted) {
    earlier(&best, ms_until(fw->last_fresh_cmd_ms + fw->cfg.watchdog_timeout_ms, fw->now_ms));
  }
  if (fw->tool_request) earlier(&best, ms_until(fw->last_tool_cmd_ms + fw->cfg.tool_timeout_ms + 1u, fw->now_ms));
  return best;
}

uint8_t swath_fw_faulted(const swath_fw_base* fw) { return fw->faulted; }
uint8_t swath_fw_tool_on(const swath_fw_base* fw) { return fw->tool_out; }

uint8_t swath_fw_fault_bits(const swath_fw_base* fw) {
  uint8_t b = fw->latched_bits;
  if (fw->crc_recent) b |= SWATH_FW_FAULT_CRC_ERRORS;
  if (fw->counter_recent) b |= SWATH_FW_FAULT_COUNTER_ERRORS;
  if (fw->inputs.estop) b |= SWATH_FW_FAULT_ESTOP;
  if (fw->inputs.motor_fault) b |= SWATH_FW_FAULT_MOTOR;
  if (fw->inputs.lift || tilted(fw)) b |= SWATH_FW_FAULT_LIFT_TILT;
  if (fw->inputs.bumper) b |= SWATH_FW_FAULT_BUMPER;
  return b;
}

swath_fw_base_state swath_fw_state(const swath_fw_base* fw) {
  if (!fw->booted) return SWATH_FW_BASE_BOOTING;
  return fw->faulted ? SWATH_FW_BASE_FAULTED : SWATH_FW_BASE_ARMED;
}

const swath_fw_stats* swath_fw_get_stats(const swath_fw_base* fw) { return &fw->stats; }
