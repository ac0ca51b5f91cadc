/* The firmware's C codec (swath_fw_proto.h) against the golden frame vectors
 * (golden_frames.txt): every frame decodes to the fields written beside it and those fields
 * encode to the same bytes; every frame marked reject is refused for the reason given.
 * A host-built C99 program (it may use stdio; the firmware itself does not).
 *   golden_frames_test PATH/golden_frames.txt     exit 0 = all vectors hold */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "swath_fw_proto.h"

#define MAX_FIELDS 16

typedef struct {
  char name[32];
  double value;
} field;

typedef struct {
  field f[MAX_FIELDS];
  int n;
} fields;

static int failures = 0;

static void put(fields* fs, const char* name, double value) {
  if (fs->n >= MAX_FIELDS) return;
  strncpy(fs->f[fs->n].name, name, sizeof fs->f[fs->n].name - 1);
  fs->f[fs->n].value = value;
  ++fs->n;
}

static int find(const fields* fs, const char* name, double* value) {
  int i;
  for (i = 0; i < fs->n; ++i) {
    if (strcmp(fs->f[i].name, name) == 0) {
      *value = fs->f[i].value;
      return 1;
    }
  }
  return 0;
}

static double get(const fields* fs, const char* name) {
  double v = 0;
  if (!find(fs, name, &v)) {
    fprintf(stderr, "golden_frames_test: field %s missing\n", name);
    ++failures;
  }
  return v;
}

static long r(double v) { return lround(v); }

static const char* const kStatusBits[7] = {"FaultWatchdog", "FaultCrcErrors", "FaultCounterErrors", "FaultEstop",
                                           "FaultMotor", "FaultLiftTilt", "FaultBumper"};

/* The host's frames: decodes f as `message` into DBC fields and, on success, encodes
 * `expected` into *again (*c: the frame's counter). */
static swath_fw_decode_error decode_host(const char* message, const swath_fw_frame* f, fields* got,
                                         const fields* expected, swath_fw_frame* again, uint8_t* c) {
  swath_fw_decode_error e = SWATH_FW_DECODE_WRONG_ID;
  if (strcmp(message, "WheelCmd") == 0) {
    swath_fw_wheel_cmd m;
    if ((e = swath_fw_decode_wheel_cmd(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "LeftSpeed", m.left_mm_s);
    put(got, "RightSpeed", m.right_mm_s);
    m.left_mm_s = (int16_t)r(get(expected, "LeftSpeed"));
    m.right_mm_s = (int16_t)r(get(expected, "RightSpeed"));
    swath_fw_encode_wheel_cmd(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "ToolCmd") == 0) {
    swath_fw_tool_cmd m;
    if ((e = swath_fw_decode_tool_cmd(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "ToolOn", m.on);
    m.on = (uint8_t)r(get(expected, "ToolOn"));
    swath_fw_encode_tool_cmd(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "RearmCmd") == 0) {
    if ((e = swath_fw_decode_rearm_cmd(f, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "RearmMagic", f->data[2]);
    swath_fw_encode_rearm_cmd((uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "HostHeartbeat") == 0) {
    swath_fw_host_heartbeat m;
    if ((e = swath_fw_decode_host_heartbeat(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "HostState", m.state);
    m.state = (uint8_t)r(get(expected, "HostState"));
    swath_fw_encode_host_heartbeat(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else {
    return SWATH_FW_DECODE_WRONG_ID;
  }
  return SWATH_FW_DECODE_OK;
}

/* The base's frames, likewise. */
static swath_fw_decode_error decode_base(const char* message, const swath_fw_frame* f, fields* got,
                                         const fields* expected, swath_fw_frame* again, uint8_t* c) {
  swath_fw_decode_error e = SWATH_FW_DECODE_WRONG_ID;
  int b;
  if (strcmp(message, "EncoderFb") == 0) {
    swath_fw_encoder_fb m;
    if ((e = swath_fw_decode_encoder_fb(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "LeftTicks", m.left_ticks);
    put(got, "RightTicks", m.right_ticks);
    put(got, "BaseTime", m.base_time_ms * 0.001);
    m.left_ticks = (int16_t)r(get(expected, "LeftTicks"));
    m.right_ticks = (int16_t)r(get(expected, "RightTicks"));
    m.base_time_ms = (uint16_t)r(get(expected, "BaseTime") * 1000.0);
    swath_fw_encode_encoder_fb(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "BatteryFb") == 0) {
    swath_fw_battery_fb m;
    if ((e = swath_fw_decode_battery_fb(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "Voltage", m.voltage_mv * 0.001);
    put(got, "Current", m.current_10ma * 0.01);
    put(got, "SoC", m.soc_half_pct * 0.5);
    m.voltage_mv = (uint16_t)r(get(expected, "Voltage") * 1000.0);
    m.current_10ma = (int16_t)r(get(expected, "Current") * 100.0);
    m.soc_half_pct = (uint8_t)r(get(expected, "SoC") * 2.0);
    swath_fw_encode_battery_fb(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "ChargerFb") == 0) {
    swath_fw_charger_fb m;
    if ((e = swath_fw_decode_charger_fb(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "ChargerContact", m.contact);
    put(got, "ChargeState", m.state);
    m.contact = (uint8_t)r(get(expected, "ChargerContact"));
    m.state = (uint8_t)r(get(expected, "ChargeState"));
    swath_fw_encode_charger_fb(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "StatusFb") == 0) {
    swath_fw_status_fb m;
    if ((e = swath_fw_decode_status_fb(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    for (b = 0; b < 7; ++b) put(got, kStatusBits[b], (m.fault_bits >> b) & 1);
    put(got, "Faulted", m.faulted);
    put(got, "ToolOn", m.tool_on);
    put(got, "EstopInput", m.estop_input);
    put(got, "CrcErrorCount", m.crc_errors);
    put(got, "CounterErrorCount", m.counter_errors);
    m.fault_bits = 0;
    for (b = 0; b < 7; ++b) m.fault_bits = (uint8_t)(m.fault_bits | (r(get(expected, kStatusBits[b])) << b));
    m.faulted = (uint8_t)r(get(expected, "Faulted"));
    m.tool_on = (uint8_t)r(get(expected, "ToolOn"));
    m.estop_input = (uint8_t)r(get(expected, "EstopInput"));
    m.crc_errors = (uint16_t)r(get(expected, "CrcErrorCount"));
    m.counter_errors = (uint16_t)r(get(expected, "CounterErrorCount"));
    swath_fw_encode_status_fb(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "VersionFb") == 0) {
    swath_fw_version_fb m;
    if ((e = swath_fw_decode_version_fb(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "FwMajor", m.fw_major);
    put(got, "FwMinor", m.fw_minor);
    put(got, "FwPatch", m.fw_patch);
    put(got, "ProtocolMajor", m.protocol_major);
    put(got, "ProtocolMinor", m.protocol_minor);
    m.fw_major = (uint8_t)r(get(expected, "FwMajor"));
    m.fw_minor = (uint8_t)r(get(expected, "FwMinor"));
    m.fw_patch = (uint8_t)r(get(expected, "FwPatch"));
    m.protocol_major = (uint8_t)r(get(expected, "ProtocolMajor"));
    m.protocol_minor = (uint8_t)r(get(expected, "ProtocolMinor"));
    swath_fw_encode_version_fb(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "FaultFb") == 0) {
    swath_fw_fault_fb m;
    if ((e = swath_fw_decode_fault_fb(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "FaultEvent", m.event);
    put(got, "FaultCode", m.code);
    put(got, "LatchedFaults", m.latched_bits);
    put(got, "BaseTime", m.base_time_ms * 0.001);
    m.event = (uint8_t)r(get(expected, "FaultEvent"));
    m.code = (uint8_t)r(get(expected, "FaultCode"));
    m.latched_bits = (uint8_t)r(get(expected, "LatchedFaults"));
    m.base_time_ms = (uint16_t)r(get(expected, "BaseTime") * 1000.0);
    swath_fw_encode_fault_fb(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else if (strcmp(message, "BaseHeartbeat") == 0) {
    swath_fw_base_heartbeat m;
    if ((e = swath_fw_decode_base_heartbeat(f, &m, c)) != SWATH_FW_DECODE_OK) return e;
    put(got, "BaseState", m.state);
    m.state = (uint8_t)r(get(expected, "BaseState"));
    swath_fw_encode_base_heartbeat(&m, (uint8_t)r(get(expected, "Counter")), again);
  } else {
    return SWATH_FW_DECODE_WRONG_ID;
  }
  return SWATH_FW_DECODE_OK;
}

static int is_one_of(const char* message, const char* const* names, int n) {
  int i;
  for (i = 0; i < n; ++i)
    if (strcmp(message, names[i]) == 0) return 1;
  return 0;
}

/* Decodes f as `message` into DBC fields; on success encodes `expected` into *again. */
static swath_fw_decode_error decode(const char* message, const swath_fw_frame* f, fields* got,
                                    const fields* expected, swath_fw_frame* again) {
  static const char* const kHost[] = {"WheelCmd", "ToolCmd", "RearmCmd", "HostHeartbeat"};
  static const char* const kBase[] = {"EncoderFb", "BatteryFb", "ChargerFb", "StatusFb",
                                      "VersionFb", "FaultFb",   "BaseHeartbeat"};
  uint8_t c = 0;
  swath_fw_decode_error e;
  if (is_one_of(message, kHost, 4)) {
    e = decode_host(message, f, got, expected, again, &c);
  } else if (is_one_of(message, kBase, 7)) {
    e = decode_base(message, f, got, expected, again, &c);
  } else {
    fprintf(stderr, "golden_frames_test: unknown message %s\n", message);
    ++failures;
    return SWATH_FW_DECODE_WRONG_ID;
  }
  if (e == SWATH_FW_DECODE_OK) put(got, "Counter", c);
  return e;
}

static const char* reject_name(swath_fw_decode_error e) {
  switch (e) {
    case SWATH_FW_DECODE_OK: return "ok";
    case SWATH_FW_DECODE_WRONG_ID: return "wrong_id";
    case SWATH_FW_DECODE_BAD_FLAGS: return "bad_flags";
    case SWATH_FW_DECODE_WRONG_DLC: return "wrong_dlc";
    case SWATH_FW_DECODE_CRC: return "crc";
    case SWATH_FW_DECODE_COUNTER_RANGE: return "counter_range";
    case SWATH_FW_DECODE_BAD_VALUE: return "bad_value";
  }
  return "?";
}

/* One line: "ID DLC DATA... | MESSAGE FIELD=VALUE..." or "... | MESSAGE reject=ERROR". */
static int parse(char* line, swath_fw_frame* f, char* message, char* reject, fields* expected) {
  char* tok = strtok(line, " \t\r\n");
  unsigned i;
  memset(f, 0, sizeof *f);
  if (!tok) return 0;
  f->id = (uint32_t)strtoul(tok, NULL, 16);
  if (!(tok = strtok(NULL, " \t\r\n"))) return 0;
  f->dlc = (uint8_t)atoi(tok);
  if (f->dlc > 8) return 0;
  for (i = 0; i < f->dlc; ++i) {
    if (!(tok = strtok(NULL, " \t\r\n"))) return 0;
    f->data[i] = (uint8_t)strtoul(tok, NULL, 16);
  }
  if (!(tok = strtok(NULL, " \t\r\n")) || strcmp(tok, "|") != 0) return 0;
  if (!(tok = strtok(NULL, " \t\r\n"))) return 0;
  strncpy(message, tok, 31);
  reject[0] = '\0';
  while ((tok = strtok(NULL, " \t\r\n")) != NULL) {
    char* eq = strchr(tok, '=');
    if (!eq) return 0;
    *eq = '\0';
    if (strcmp(tok, "reject") == 0) {
      strncpy(reject, eq + 1, 31);
    } else {
      put(expected, tok, atof(eq + 1));
    }
  }
  return 1;
}

static void check_line(int n, char* line, int* accepted, int* rejected) {
  swath_fw_frame f, again;
  char message[32] = {0}, reject[32] = {0};
  fields expected, got;
  swath_fw_decode_error e;
  int i;
  double v = 0;
  memset(&expected, 0, sizeof expected);
  memset(&got, 0, sizeof got);
  memset(&again, 0, sizeof again);
  if (!parse(line, &f, message, reject, &expected)) {
    fprintf(stderr, "golden_frames.txt:%d: unparsed line\n", n);
    ++failures;
    return;
  }
  e = decode(message, &f, &got, &expected, &again);
  if (reject[0]) {
    ++*rejected;
    if (strcmp(reject_name(e), reject) != 0) {
      fprintf(stderr, "golden_frames.txt:%d: %s: expected reject=%s, got %s\n", n, message, reject, reject_name(e));
      ++failures;
    }
    return;
  }
  ++*accepted;
  if (e != SWATH_FW_DECODE_OK) {
    fprintf(stderr, "golden_frames.txt:%d: %s refused: %s\n", n, message, reject_name(e));
    ++failures;
    return;
  }
  if (got.n != expected.n) {
    fprintf(stderr, "golden_frames.txt:%d: %s: %d fields decoded, %d written\n", n, message, got.n, expected.n);
    ++failures;
  }
  for (i = 0; i < expected.n; ++i) {
    if (!find(&got, expected.f[i].name, &v) || fabs(v - expected.f[i].value) > 1e-9) {
      fprintf(stderr, "golden_frames.txt:%d: %s.%s = %g, decoded %g\n", n, message, expected.f[i].name,
              expected.f[i].value, v);
      ++failures;
    }
  }
  if (again.id != f.id || again.dlc != f.dlc || memcmp(again.data, f.data, f.dlc) != 0) {
    fprintf(stderr, "golden_frames.txt:%d: %s: the fields encode to other bytes\n", n, message);
    ++failures;
  }
}

int main(int argc, char** argv) {
  FILE* in;
  char line[512];
  int n = 0, accepted = 0, rejected = 0;
  if (argc != 2) {
    fprintf(stderr, "usage: golden_frames_test golden_frames.txt\n");
    return 2;
  }
  in = fopen(argv[1], "r");
  if (!in) {
    fprintf(stderr, "golden_frames_test: cannot open %s\n", argv[1]);
    return 2;
  }
  while (fgets(line, sizeof line, in)) {
    ++n;
    if (line[0] == '#' || line[0] == '\n') continue;
    check_line(n, line, &accepted, &rejected);
  }
  fclose(in);
  if (accepted != 19 || rejected != 10) {
    fprintf(stderr, "golden_frames_test: %d frames to accept and %d to refuse, expected 19 and 10\n", accepted,
            rejected);
    ++failures;
  }
  printf("golden_frames_test: %d accepted, %d refused, %d failures\n", accepted, rejected, failures);
  return failures == 0 ? 0 : 1;
}
