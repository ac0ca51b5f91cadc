/* A bare-metal Cortex-M4F board for the firmware's link check and size report: the vector
 * table, the reset handler (.data copy, .bss zero), a 1 ms SysTick, the hardware hooks on
 * stand-in peripheral registers, and the string.h functions the firmware may call (the image
 * links with -nostdlib: no C library at all). Never run; it has to link, with every symbol
 * resolved, and shows what the firmware costs in flash and RAM. */
#include <stddef.h>
#include <stdint.h>

#include "../swath_fw_base.h"

/* ---- stand-in peripherals: volatile, so no hook is optimised away ----------------------- */

static volatile uint32_t systick_ms;
static volatile uint32_t can_rx_pending, can_rx_id, can_rx_dlc, can_rx_data[2];
static volatile uint32_t can_tx_id, can_tx_dlc, can_tx_data[2], can_tx_timeout_ms;
static volatile int32_t motor_left_mm_s, motor_right_mm_s;
static volatile uint32_t motor_ramp_mm_s2, tool_gpio, gpio_inputs;
static volatile int32_t encoder_left, encoder_right, tilt_urad;
static volatile uint32_t adc_battery_mv, adc_soc_permille, charger_state;
static volatile int32_t adc_current_ma;

static uint32_t hw_millis(void* ctx) {
  (void)ctx;
  return systick_ms;
}

static swath_fw_rx_result hw_can_receive(void* ctx, swath_fw_frame* out) {
  uint32_t i;
  (void)ctx;
  if (!can_rx_pending) return SWATH_FW_RX_NONE;
  out->id = can_rx_id & 0x7FFu;
  out->flags = (can_rx_id & 0x80000000u) ? SWATH_FW_FRAME_EXTENDED : 0u;
  out->dlc = (uint8_t)(can_rx_dlc & 0xFu);
  for (i = 0; i < 8u; ++i) out->data[i] = (uint8_t)(can_rx_data[i / 4u] >> (8u * (i % 4u)));
  can_rx_pending = 0u;
  return SWATH_FW_RX_FRAME;
}

static int hw_can_send(void* ctx, const swath_fw_frame* f, uint32_t timeout_ms) {
  uint32_t i, w[2] = {0u, 0u};
  (void)ctx;
  for (i = 0; i < 8u; ++i) w[i / 4u] |= (uint32_t)f->data[i] << (8u * (i % 4u));
  can_tx_data[0] = w[0];
  can_tx_data[1] = w[1];
  can_tx_dlc = f->dlc;
  can_tx_timeout_ms = timeout_ms;
  can_tx_id = f->id;
  return 0;
}

static void hw_set_wheels(void* ctx, int16_t left_mm_s, int16_t right_mm_s, uint32_t ramp_mm_s2) {
  (void)ctx;
  motor_left_mm_s = left_mm_s;
  motor_right_mm_s = right_mm_s;
  motor_ramp_mm_s2 = ramp_mm_s2;
}

static void hw_set_tool(void* ctx, uint8_t on) {
  (void)ctx;
  tool_gpio = on;
}

static void hw_read_encoders(void* ctx, int32_t* left, int32_t* right) {
  (void)ctx;
  *left = encoder_left;
  *right = encoder_right;
}

static void hw_read_inputs(void* ctx, swath_fw_inputs* out) {
  const uint32_t g = gpio_inputs;
  (void)ctx;
  out->estop = (uint8_t)(g & 1u);
  out->motor_fault = (uint8_t)((g >> 1) & 1u);
  out->lift = (uint8_t)((g >> 2) & 1u);
  out->bumper = (uint8_t)((g >> 3) & 1u);
  out->reset_button = (uint8_t)((g >> 4) & 1u);
  out->charger_contact = (uint8_t)((g >> 5) & 1u);
  out->tilt_urad = tilt_urad;
}

static void hw_read_power(void* ctx, swath_fw_power* out) {
  (void)ctx;
  out->voltage_mv = (uint16_t)adc_battery_mv;
  out->current_ma = adc_current_ma;
  out->soc_permille = (uint16_t)adc_soc_permille;
  out->charge_state = (uint8_t)charger_state;
}

/* ---- the application ------------------------------------------------------------------- */

static swath_fw_base firmware;

int main(void);
int main(void) {
  swath_fw_hw hw;
  const swath_fw_config cfg = swath_fw_default_config();
  hw.ctx = 0;
  hw.millis = hw_millis;
  hw.can_receive = hw_can_receive;
  hw.can_send = hw_can_send;
  hw.set_wheels = hw_set_wheels;
  hw.set_tool = hw_set_tool;
  hw.read_encoders = hw_read_encoders;
  hw.read_inputs = hw_read_inputs;
  hw.read_power = hw_read_power;
  if (swath_fw_init(&firmware, &cfg, &hw) != SWATH_FW_CONFIG_OK) {
    for (;;) {
    }
  }
  for (;;) {
    swath_fw_poll(&firmware);
    __asm__ volatile("wfi"); /* woken by SysTick, CAN and GPIO interrupts */
  }
}

/* ---- startup --------------------------------------------------------------------------- */

extern uint32_t _estack, _sidata, _sdata, _edata, _sbss, _ebss;

void Reset_Handler(void);
void Default_Handler(void);
void SysTick_Handler(void);

void Reset_Handler(void) {
  uint32_t* src = &_sidata;
  uint32_t* dst = &_sdata;
  while (dst < &_edata) *dst++ = *src++;
  for (dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  (void)main();
  for (;;) {
  }
}

void Default_Handler(void) {
  for (;;) {
  }
}

void SysTick_Handler(void) { systick_ms = systick_ms + 1u; }

typedef struct {
  uint32_t* initial_sp;
  void (*handlers[15])(void);
} vector_table;

__attribute__((section(".isr_vector"), used)) const vector_table vectors = {
    &_estack,
    {Reset_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     0, 0, 0, 0, Default_Handler, Default_Handler, 0, Default_Handler, SysTick_Handler}};

/* ---- string.h: the only C library the firmware may use --------------------------------- */

void* memcpy(void* dst, const void* src, size_t n);
void* memset(void* dst, int c, size_t n);

void* memcpy(void* dst, const void* src, size_t n) {
  unsigned char* d = (unsigned char*)dst;
  const unsigned char* s = (const unsigned char*)src;
  while (n--) *d++ = *s++;
  return dst;
}

void* memset(void* dst, int c, size_t n) {
  unsigned char* d = (unsigned char*)dst;
  while (n--) *d++ = (unsigned char)c;
  return dst;
}
