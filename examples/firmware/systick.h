/* SysTick as a free-running 64-bit tick counter.
 *
 * SysTick runs from the processor clock (CLKSOURCE = 1), reload 2^24 - 1; a wrap interrupt
 * extends it to 64 bits.  On QEMU mps2-an386 the processor clock is 25 MHz, so one tick is
 * 40 ns of virtual time; with -icount shift=0 (one instruction = 1 virtual ns) that is
 * 40 instructions per tick.  See README.md for the measured relation. */
#ifndef FW_SYSTICK_H
#define FW_SYSTICK_H

#include <stdint.h>

void systick_init(void);
uint64_t systick_now(void);
/* Ticks spent in a loop of exactly 2*n instructions (subs/bne), n >= 1; plus the fixed
 * cost of two systick_now() calls (measure it with a small n). */
uint32_t systick_calibrate(uint32_t n);

#endif
