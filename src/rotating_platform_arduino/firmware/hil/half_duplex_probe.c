/* TEST ONLY (not firmware): a bare ATmega2560 program that sends AX-12A PINGs on USART1 at 1 Mbps
 * with the 74LS241 direction pin (PA0 = D22) handled in one of four ways (PROBE_MODE):
 *   0 correct: TX, bytes, wait for TXC1, RX            -> no half-duplex error
 *   1 early:   RX right after the last UDR1 write       -> early_switches (a missing Serial1.flush())
 *   2 stuck:   never back to RX                         -> reply_collisions
 *   3 no-TX:   the pin never goes to TX                 -> bytes_while_rx, no replies
 * The harness must flag exactly the error of each mode (test_rpa_firmware.py). */
#include <avr/io.h>

#ifndef PROBE_MODE
#define PROBE_MODE 0
#endif

static void send(const uint8_t *p, uint8_t n) {
  if (PROBE_MODE != 3) PORTA |= _BV(PA0);   /* TX */
  for (uint8_t i = 0; i < n; ++i) {
    while (!(UCSR1A & _BV(UDRE1))) {}
    UCSR1A |= _BV(TXC1);                    /* clear TXC (write one) with every byte, as the Arduino core */
    UDR1 = p[i];
  }
  if (PROBE_MODE == 0) {
    while (!(UCSR1A & _BV(TXC1))) {}        /* the last stop bit has left */
  }
  if (PROBE_MODE != 2) PORTA &= ~_BV(PA0);  /* RX */
}

int main(void) {
  static const uint8_t ping[] = {0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB};
  DDRA |= _BV(PA0);
  UCSR1A = _BV(U2X1);
  UBRR1 = 1;                                /* 1 Mbps at 16 MHz with U2X */
  UCSR1B = _BV(TXEN1) | _BV(RXEN1);
  for (;;) {
    send(ping, sizeof(ping));
    for (volatile uint16_t d = 0; d < 2000; ++d) {}   /* ~1 ms for the status packet */
    while (UCSR1A & _BV(RXC1)) (void)UDR1;
  }
}
