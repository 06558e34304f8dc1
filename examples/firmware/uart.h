/* Polling driver for the CMSDK APB UART0 (no interrupts, no buffers). */
#ifndef FW_UART_H
#define FW_UART_H

#include <stdint.h>

void uart_init(uint32_t baud);
void uart_putc(uint8_t c);
/* Next received byte (0..255), or -1 when none is waiting. */
int uart_getc_nonblock(void);

#endif
