/* Dynamixel AX-12A emulator on a simavr USART (see ax12_emulator.h). */
#include "ax12_emulator.h"

#include <string.h>

#include "avr_ioport.h"
#include "avr_uart.h"
#include "sim_cycle_timers.h"
#include "sim_time.h"

enum { INST_PING = 1, INST_READ = 2, INST_WRITE = 3, INST_REG_WRITE = 4, INST_ACTION = 5, INST_RESET = 6,
       INST_SYNC_WRITE = 0x83 };
enum { ERR_ANGLE = 1 << 1, ERR_RANGE = 1 << 3, ERR_CHECKSUM = 1 << 4, ERR_INSTRUCTION = 1 << 6 };
enum { A_MODEL = 0, A_FIRMWARE = 2, A_ID = 3, A_BAUD = 4, A_RETURN_DELAY = 5, A_CW_LIMIT = 6, A_CCW_LIMIT = 8,
       A_TEMP_LIMIT = 11, A_MIN_V = 12, A_MAX_V = 13, A_MAX_TORQUE = 14, A_STATUS_LEVEL = 16, A_ALARM_LED = 17,
       A_SHUTDOWN = 18, A_TORQUE_ENABLE = 24, A_CW_MARGIN = 26, A_CCW_MARGIN = 27, A_CW_SLOPE = 28,
       A_CCW_SLOPE = 29, A_GOAL = 30, A_SPEED = 32, A_TORQUE_LIMIT = 34, A_PRESENT_POS = 36,
       A_PRESENT_SPEED = 38, A_PRESENT_LOAD = 40, A_VOLTAGE = 42, A_TEMPERATURE = 43, A_REGISTERED = 44,
       A_MOVING = 46, A_LOCK = 47, A_PUNCH = 48 };

#define BROADCAST_ID 0xFE
#define BYTE_US 10              /* 10 bits at 1 Mbps */
#define PARSER_GAP_US 1000      /* a gap this long inside a packet restarts the parser */
#define RPM_PER_UNIT 0.111      /* joint-mode Moving Speed */
#define MAX_RPM 59.0            /* Moving Speed 0: no speed control, about this fast */
#define RAW_PER_DEG (1024.0 / 300.0)
#define TXC_BIT 6

static uint16_t get16(const uint8_t *t, int a) { return (uint16_t)(t[a] | (t[a + 1] << 8)); }
static void set16(uint8_t *t, int a, uint16_t v) { t[a] = v & 0xFF; t[a + 1] = v >> 8; }

uint8_t ax12_checksum(const uint8_t *bytes, int n) {
  uint8_t s = 0;
  for (int i = 0; i < n; ++i) s += bytes[i];
  return (uint8_t)~s;
}

static void factory_defaults(ax12_emulator_t *e, uint8_t id) {
  uint8_t *t = e->table;
  memset(t, 0, AX12_TABLE_SIZE);
  set16(t, A_MODEL, 12);
  t[A_FIRMWARE] = 24;
  t[A_ID] = id;
  t[A_BAUD] = 1;
  t[A_RETURN_DELAY] = 250;
  set16(t, A_CCW_LIMIT, 1023);
  t[A_TEMP_LIMIT] = 70;
  t[A_MIN_V] = 60;
  t[A_MAX_V] = 140;
  set16(t, A_MAX_TORQUE, 1023);
  t[A_STATUS_LEVEL] = 2;
  t[A_ALARM_LED] = 36;
  t[A_SHUTDOWN] = 36;
  t[A_CW_MARGIN] = t[A_CCW_MARGIN] = 1;
  t[A_CW_SLOPE] = t[A_CCW_SLOPE] = 32;
  set16(t, A_TORQUE_LIMIT, 1023);
  t[A_VOLTAGE] = 120;
  t[A_TEMPERATURE] = 35;
  set16(t, A_PUNCH, 32);
}

static double raw_per_s(uint16_t speed) {
  double rpm = speed == 0 ? MAX_RPM : speed * RPM_PER_UNIT;
  if (rpm > MAX_RPM) rpm = MAX_RPM;
  return rpm * 6.0 * RAW_PER_DEG;
}

/* Moves position_raw towards the goal for the simulated time since the last update. */
double ax12_position(ax12_emulator_t *e) {
  uint64_t now = e->avr->cycle;
  double dt = (double)(now - e->motion_cycle) / (double)e->avr->frequency;
  e->motion_cycle = now;
  uint8_t *t = e->table;
  double goal = get16(t, A_GOAL), step = raw_per_s(get16(t, A_SPEED)) * dt;
  int moving = 0;
  if (t[A_TORQUE_ENABLE]) {
    double d = goal - e->position_raw;
    if (d > step) { e->position_raw += step; moving = 1; }
    else if (d < -step) { e->position_raw -= step; moving = 1; }
    else e->position_raw = goal;
  }
  uint16_t p = (uint16_t)(e->position_raw + 0.5);
  set16(t, A_PRESENT_POS, p);
  set16(t, A_PRESENT_SPEED, moving ? get16(t, A_SPEED) : 0);
  t[A_MOVING] = (uint8_t)moving;
  return e->position_raw;
}

static avr_cycle_count_t send_next_byte(struct avr_t *avr, avr_cycle_count_t when, void *param) {
  ax12_emulator_t *e = (ax12_emulator_t *)param;
  if (e->tx_pos >= e->tx_len) return 0;
  if (e->xoff) return when + avr_usec_to_cycles(avr, BYTE_US);  /* fifo full: retry a byte later */
  if (e->dir_tx) e->count.reply_collisions++;                  /* buffer points the other way */
  else avr_raise_irq(e->uart_in, e->tx[e->tx_pos]);
  e->tx_pos++;
  return e->tx_pos < e->tx_len ? when + avr_usec_to_cycles(avr, BYTE_US) : 0;
}

static void reply(ax12_emulator_t *e, uint8_t err, const uint8_t *params, int n) {
  uint8_t *p = e->tx;
  p[0] = p[1] = 0xFF;
  p[2] = e->table[A_ID];
  p[3] = (uint8_t)(n + 2);
  p[4] = err;
  memcpy(p + 5, params, n);
  p[5 + n] = ax12_checksum(p + 2, n + 3);
  e->tx_len = n + 6;
  e->tx_pos = 0;
  e->count.replies++;
  uint32_t delay_us = 2u * e->table[A_RETURN_DELAY] + BYTE_US;  /* last byte's stop bit, then delay */
  avr_cycle_timer_register_usec(e->avr, delay_us, send_next_byte, e);
}

/* Applies a write of n bytes at addr; returns the error bits (range / angle limit / instruction). */
static uint8_t write_table(ax12_emulator_t *e, uint8_t addr, const uint8_t *d, int n) {
  uint8_t *t = e->table;
  if (addr + n > AX12_TABLE_SIZE || addr < A_ID) return ERR_RANGE;
  uint8_t copy[AX12_TABLE_SIZE];
  memcpy(copy, t, AX12_TABLE_SIZE);
  memcpy(copy + addr, d, n);
  if (addr <= A_GOAL + 1 && addr + n > A_GOAL) {
    uint16_t g = get16(copy, A_GOAL);
    if (g > 1023) { e->count.range_errors++; return ERR_RANGE; }
    if (g < get16(t, A_CW_LIMIT) || g > get16(t, A_CCW_LIMIT)) { e->count.range_errors++; return ERR_ANGLE; }
    ax12_position(e);  /* finish the motion towards the old goal first */
    copy[A_TORQUE_ENABLE] = 1;
    e->count.goal_writes++;
    if (e->count.min_goal_raw < 0 || g < e->count.min_goal_raw) e->count.min_goal_raw = g;
    if (g > e->count.max_goal_raw) e->count.max_goal_raw = g;
  } else {
    ax12_position(e);
  }
  memcpy(t + addr, copy + addr, n);
  return 0;
}

static void execute(ax12_emulator_t *e, const uint8_t *pk, int len) {
  uint8_t id = pk[2], inst = pk[4];
  const uint8_t *prm = pk + 5;
  int n = pk[3] - 2;
  int ours = id == e->table[A_ID], answer = ours && !e->silent;
  uint8_t level = e->table[A_STATUS_LEVEL], err = 0, data[AX12_TABLE_SIZE];
  (void)len;
  e->count.packets++;
  switch (inst) {
    case INST_PING:
      if (answer) reply(e, 0, 0, 0);
      return;
    case INST_READ:
      if (n != 2 || prm[0] + prm[1] > AX12_TABLE_SIZE) { if (answer) reply(e, ERR_INSTRUCTION, 0, 0); return; }
      ax12_position(e);
      memcpy(data, e->table + prm[0], prm[1]);
      if (answer && level >= 1) reply(e, 0, data, prm[1]);
      return;
    case INST_WRITE:
      err = n >= 2 ? write_table(e, prm[0], prm + 1, n - 1) : ERR_INSTRUCTION;
      break;
    case INST_REG_WRITE:
      if (n < 2 || prm[0] + n - 1 > AX12_TABLE_SIZE) { err = ERR_INSTRUCTION; break; }
      e->reg_addr = prm[0];
      e->reg_len = n - 1;
      memcpy(e->reg_data, prm + 1, n - 1);
      e->table[A_REGISTERED] = 1;
      break;
    case INST_ACTION:  /* usually broadcast; applies the registered write */
      if (e->table[A_REGISTERED]) {
        write_table(e, (uint8_t)e->reg_addr, e->reg_data, e->reg_len);
        e->table[A_REGISTERED] = 0;
      }
      break;
    case INST_SYNC_WRITE: {
      int l = n >= 2 ? prm[1] : 0;
      for (int i = 2; l > 0 && i + l < n + 1; i += l + 1)
        if (prm[i] == e->table[A_ID]) write_table(e, prm[0], prm + i + 1, l);
      return;  /* broadcast: never answered */
    }
    case INST_RESET:
      factory_defaults(e, 1);
      break;
    default:
      err = ERR_INSTRUCTION;
  }
  if (answer && level >= 2) reply(e, err, 0, 0);
}

static void parse_byte(ax12_emulator_t *e, uint8_t b) {
  uint64_t now = e->avr->cycle;
  if (e->rx_len > 0 && now - e->rx_last_cycle > avr_usec_to_cycles(e->avr, PARSER_GAP_US)) e->rx_len = 0;
  e->rx_last_cycle = now;
  if (e->rx_len < 2 && b != 0xFF) { e->rx_len = 0; return; }
  if (e->rx_len == 2 && b == 0xFF) return;  /* extra preamble byte */
  e->rx[e->rx_len++] = b;
  if (e->rx_len < 4) return;
  int total = e->rx[3] + 4;
  if (e->rx[3] < 2 || total > (int)sizeof(e->rx)) { e->rx_len = 0; return; }
  if (e->rx_len < total) return;
  e->rx_len = 0;
  uint8_t id = e->rx[2];
  if (id != e->table[A_ID] && id != BROADCAST_ID) return;
  if (ax12_checksum(e->rx + 2, total - 3) != e->rx[total - 1]) {
    e->count.checksum_errors++;
    if (id == e->table[A_ID] && !e->silent) reply(e, ERR_CHECKSUM, 0, 0);
    return;
  }
  execute(e, e->rx, total);
}

static void on_uart_output(struct avr_irq_t *irq, uint32_t value, void *param) {
  ax12_emulator_t *e = (ax12_emulator_t *)param;
  (void)irq;
  e->last_out_cycle = e->avr->cycle;
  e->any_output = 1;
  if (!e->dir_tx) { e->count.bytes_while_rx++; return; }
  parse_byte(e, (uint8_t)value);
}

static void on_direction(struct avr_irq_t *irq, uint32_t value, void *param) {
  ax12_emulator_t *e = (ax12_emulator_t *)param;
  (void)irq;
  int tx = value != 0;
  /* simavr raises TXC after every byte (no double buffering), so TXC alone cannot tell; the
   * physical test is whether the last byte written to UDR is still on the wire */
  int on_wire = e->any_output && e->avr->cycle - e->last_out_cycle < avr_usec_to_cycles(e->avr, BYTE_US);
  if (e->dir_tx && !tx && (on_wire || !(e->avr->data[e->ucsra_addr] & (1 << TXC_BIT)))) e->count.early_switches++;
  e->dir_tx = tx;
}

static void on_xon(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq; (void)value;
  ((ax12_emulator_t *)param)->xoff = 0;
}

static void on_xoff(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq; (void)value;
  ((ax12_emulator_t *)param)->xoff = 1;
}

void ax12_init(ax12_emulator_t *e, struct avr_t *avr, char uart, char port, int pin, uint8_t id,
               uint16_t start_raw) {
  memset(e, 0, sizeof(*e));
  e->avr = avr;
  e->ucsra_addr = uart == '0' ? 0xC0 : uart == '1' ? 0xC8 : uart == '2' ? 0xD0 : 0x130;  /* ATmega2560 */
  factory_defaults(e, id);
  set16(e->table, A_GOAL, start_raw);
  e->position_raw = start_raw;
  e->motion_cycle = avr->cycle;
  e->count.min_goal_raw = e->count.max_goal_raw = -1;
  e->uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(uart), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(uart), UART_IRQ_OUTPUT), on_uart_output, e);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(uart), UART_IRQ_OUT_XON), on_xon, e);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(uart), UART_IRQ_OUT_XOFF), on_xoff, e);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(port), pin), on_direction, e);
}
