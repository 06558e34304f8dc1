#include "systick.h"

#include "board.h"

#define SYST_RELOAD 0x00FFFFFFu

/* Driver state: number of SysTick wraps (written by the ISR only). */
static volatile uint32_t systick_wraps;

void SysTick_Handler(void);
void SysTick_Handler(void)
{
    systick_wraps = systick_wraps + 1u;
}

void systick_init(void)
{
    SYST_CSR = 0u;
    SYST_RVR = SYST_RELOAD;
    SYST_CVR = 0u; /* any write clears the counter */
    systick_wraps = 0u;
    SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
}

uint64_t systick_now(void)
{
    uint32_t primask;
    uint32_t wraps;
    uint32_t val;
    __asm volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
    wraps = systick_wraps;
    val = SYST_CVR;
    if (SCB_ICSR & SCB_ICSR_PENDSTSET) {
        /* wrapped, interrupt not taken yet: count it and re-read after the wrap */
        val = SYST_CVR;
        wraps += 1u;
    }
    __asm volatile("msr primask, %0" ::"r"(primask) : "memory");
    return ((uint64_t)wraps << 24) | (uint64_t)(SYST_RELOAD - val);
}

uint32_t systick_calibrate(uint32_t n)
{
    uint64_t t0;
    uint64_t t1;
    if (n == 0u) {
        n = 1u;
    }
    t0 = systick_now();
    __asm volatile("1:\n\tsubs %0, %0, #1\n\tbne 1b" : "+r"(n)::"cc");
    t1 = systick_now();
    return (uint32_t)(t1 - t0);
}
