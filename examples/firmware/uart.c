#include "uart.h"

#include "board.h"

void uart_init(uint32_t baud)
{
    uint32_t div = FW_SYSCLK_HZ / baud;
    UART0_CTRL = 0u;
    UART0_BAUDDIV = div < 16u ? 16u : div; /* CMSDK: BAUDDIV >= 16 */
    UART0_CTRL = UART_CTRL_TXEN | UART_CTRL_RXEN;
}

void uart_putc(uint8_t c)
{
    while (UART0_STATE & UART_STATE_TXFULL) {
    }
    UART0_DATA = c;
}

int uart_getc_nonblock(void)
{
    if (UART0_STATE & UART_STATE_RXFULL) {
        return (int)(UART0_DATA & 0xFFu);
    }
    return -1;
}
