/* MPS2 AN386 (Cortex-M4F) as emulated by qemu-system-arm -M mps2-an386.
 * Only what this firmware touches: SCB (CPACR, ICSR), SysTick, CMSDK APB UART0. */
#ifndef FW_BOARD_H
#define FW_BOARD_H

#include <stdint.h>

#define FW_REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))

/* System control block */
#define SCB_ICSR FW_REG32(0xE000ED04u)
#define SCB_ICSR_PENDSTSET (1u << 26)
#define SCB_CPACR FW_REG32(0xE000ED88u)

/* SysTick */
#define SYST_CSR FW_REG32(0xE000E010u)
#define SYST_RVR FW_REG32(0xE000E014u)
#define SYST_CVR FW_REG32(0xE000E018u)
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_TICKINT (1u << 1)
#define SYST_CSR_CLKSOURCE (1u << 2) /* 1 = processor clock */

/* Processor / SysTick clock of the board (QEMU mps2: SYSCLK 25 MHz). */
#define FW_SYSCLK_HZ 25000000u

/* CMSDK APB UART0 */
#define UART0_BASE 0x40004000u
#define UART0_DATA FW_REG32(UART0_BASE + 0x00u)
#define UART0_STATE FW_REG32(UART0_BASE + 0x04u)
#define UART0_CTRL FW_REG32(UART0_BASE + 0x08u)
#define UART0_BAUDDIV FW_REG32(UART0_BASE + 0x10u)
#define UART_STATE_TXFULL (1u << 0)
#define UART_STATE_RXFULL (1u << 1)
#define UART_CTRL_TXEN (1u << 0)
#define UART_CTRL_RXEN (1u << 1)

#endif
