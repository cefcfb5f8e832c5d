/* Dynamixel AX-12A (protocol 1.0) emulator on a simavr USART, behind a 74LS241 direction pin.
 * Bytes from the firmware arrive on UART_IRQ_OUTPUT; status bytes go back on UART_IRQ_INPUT,
 * scheduled in simulated time after the Return Delay Time (addr 5, 2 us units) plus one byte time
 * each. Position moves towards Goal Position at Moving Speed (0.111 rpm/unit, 0 = maximum).
 * It flags half-duplex errors: the direction pin going TX->RX while the last byte is still on
 * the wire or UCSRnA.TXC is clear (early switch), bytes sent while the pin says RX, and reply bytes due while the pin says TX. */
#ifndef AX12_EMULATOR_H
#define AX12_EMULATOR_H

#include <stdint.h>

#include "sim_avr.h"
#include "sim_irq.h"

#define AX12_TABLE_SIZE 50

typedef struct ax12_counters_t {
  uint32_t packets;          /* instruction packets addressed to us or broadcast, checksum ok */
  uint32_t checksum_errors;  /* instruction packets with a bad checksum */
  uint32_t replies;          /* status packets sent */
  uint32_t early_switches;   /* direction pin TX->RX before the last stop bit left (TXC clear) */
  uint32_t bytes_while_rx;   /* bytes the firmware sent while the pin said RX (lost) */
  uint32_t reply_collisions; /* status bytes due while the pin said TX (lost) */
  uint32_t goal_writes;      /* accepted Goal Position writes */
  uint32_t range_errors;     /* writes rejected with the range or angle-limit error bit */
  int32_t min_goal_raw, max_goal_raw; /* extremes of the accepted goals (-1 before any) */
} ax12_counters_t;

typedef struct ax12_emulator_t {
  struct avr_t *avr;
  avr_irq_t *uart_in;      /* UART_IRQ_INPUT of the servo's USART */
  uint16_t ucsra_addr;     /* data address of UCSRnA (TXC is bit 6) */
  int dir_tx;              /* direction pin level: 1 = TX (firmware -> bus) */
  int xoff;                /* the USART input fifo is full */
  int silent;              /* 1: the servo does not answer at all (cable pulled) */
  int any_output;          /* a byte has been written to UDR since reset */
  uint64_t last_out_cycle; /* avr cycle of the last UDR write (the byte then takes 10 us) */
  uint8_t table[AX12_TABLE_SIZE];
  double position_raw;     /* present position, raw units, continuous */
  uint8_t reg_data[AX12_TABLE_SIZE];  /* REG_WRITE held until ACTION */
  int reg_addr, reg_len;
  uint64_t motion_cycle;   /* avr cycle of the last motion update */
  /* instruction parser */
  uint8_t rx[64];
  int rx_len;
  uint64_t rx_last_cycle;
  /* pending status packet */
  uint8_t tx[64];
  int tx_len, tx_pos;
  ax12_counters_t count;
} ax12_emulator_t;

/* Attaches to USART `uart` ('1') and direction pin (`port` 'A', `pin` 0 = D22 on the Mega). */
void ax12_init(ax12_emulator_t *e, struct avr_t *avr, char uart, char port, int pin, uint8_t id,
               uint16_t start_raw);
/* Present position (raw) after moving up to the current simulated time. */
double ax12_position(ax12_emulator_t *e);
/* Checksum of protocol 1.0: ~(sum of bytes) & 0xFF. */
uint8_t ax12_checksum(const uint8_t *bytes, int n);

#endif
