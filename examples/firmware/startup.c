/* Vector table and reset handler for the Cortex-M4F of QEMU mps2-an386. */
#include <stdint.h>

#include "board.h"

/* linker script symbols */
extern uint32_t __data_load__;
extern uint32_t __data_start__;
extern uint32_t __data_end__;
extern uint32_t __bss_start__;
extern uint32_t __bss_end__;
extern uint32_t __stack_bottom__;
extern uint32_t __stack_top__;

int main(void);
void Reset_Handler(void);
void Default_Handler(void);
void SysTick_Handler(void);        /* systick.c */
void fw_fault(uint32_t exception); /* main.c: report and halt */

#define FW_STACK_PAINT 0xC0FFEE11u

typedef void (*vector_t)(void);

__attribute__((section(".isr_vector"), used)) const vector_t fw_vector_table[16] = {
    (vector_t)(uintptr_t)&__stack_top__, /* initial MSP */
    Reset_Handler,
    Default_Handler, /* NMI */
    Default_Handler, /* HardFault */
    Default_Handler, /* MemManage */
    Default_Handler, /* BusFault */
    Default_Handler, /* UsageFault */
    0,
    0,
    0,
    0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMon */
    0,
    Default_Handler, /* PendSV */
    SysTick_Handler,
};

void Default_Handler(void)
{
    uint32_t ipsr;
    __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
    fw_fault(ipsr & 0x1FFu);
}

void Reset_Handler(void)
{
    volatile uint32_t *dst;
    const volatile uint32_t *src;
    uint32_t sp;

    /* FPU first: CP10/CP11 full access, before any floating-point instruction. */
    SCB_CPACR |= (0xFu << 20);
    __asm volatile("dsb\n\tisb" ::: "memory");

    /* .data from its load image in flash, .bss to zero (volatile: no libc calls here) */
    src = &__data_load__;
    for (dst = &__data_start__; dst < &__data_end__; ++dst, ++src) {
        *dst = *src;
    }
    for (dst = &__bss_start__; dst < &__bss_end__; ++dst) {
        *dst = 0u;
    }

    /* paint the free stack (leaving 256 bytes below the current SP) for the high-water mark */
    __asm volatile("mov %0, sp" : "=r"(sp));
    for (dst = &__stack_bottom__; (uintptr_t)dst < (uintptr_t)sp - 256u; ++dst) {
        *dst = FW_STACK_PAINT;
    }

    (void)main();
    for (;;) {
    }
}

/* Bytes of stack ever used (painted words that were overwritten), for the INFO reply. */
uint32_t fw_stack_used(void);
uint32_t fw_stack_used(void)
{
    const uint32_t *p = &__stack_bottom__;
    while (p < &__stack_top__ && *p == FW_STACK_PAINT) {
        ++p;
    }
    return (uint32_t)((uintptr_t)&__stack_top__ - (uintptr_t)p);
}

uint32_t fw_stack_size(void);
uint32_t fw_stack_size(void)
{
    return (uint32_t)((uintptr_t)&__stack_top__ - (uintptr_t)&__stack_bottom__);
}
