#include "protocol.h"

#include <string.h>

#include "systick.h"
#include "uart.h"

uint32_t fw_crc32_update(uint32_t crc, const uint8_t *data, uint32_t n)
{
    /* crc is the running register (start with 0xFFFFFFFF, final xor 0xFFFFFFFF) */
    uint32_t i;
    for (i = 0u; i < n; ++i) {
        uint32_t k;
        crc ^= data[i];
        for (k = 0u; k < 8u; ++k) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return crc;
}

static uint16_t get_u16(const uint8_t *p)
{
    return (uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8));
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

void fw_rx_init(fw_rx_t *rx)
{
    rx->n = 0u;
}

static void rx_drop(fw_rx_t *rx, uint32_t k)
{
    if (k >= rx->n) {
        rx->n = 0u;
    } else {
        memmove(rx->buf, rx->buf + k, rx->n - k);
        rx->n -= k;
    }
}

/* Receive until at least k bytes are buffered.  Returns 1 on success, 0 when a partial
 * frame has seen no byte for FW_RX_TIMEOUT_TICKS.  With an empty buffer it waits forever. */
static int rx_fill(fw_rx_t *rx, uint32_t k)
{
    uint64_t last = systick_now();
    while (rx->n < k) {
        int c = uart_getc_nonblock();
        if (c >= 0) {
            rx->buf[rx->n++] = (uint8_t)c;
            last = systick_now();
        } else if (rx->n > 0u && systick_now() - last > (uint64_t)FW_RX_TIMEOUT_TICKS) {
            return 0;
        }
    }
    return 1;
}

static void rx_truncated(fw_rx_t *rx)
{
    /* The line went idle inside a frame.  Answer once the frame is recognisable (both magic
     * bytes), then drop its first byte and rescan what is buffered: a good frame sent right
     * behind the truncated one is still found; stray bytes go silently. */
    if (rx->n >= 2u && rx->buf[0] == FW_MAGIC0 && rx->buf[1] == FW_MAGIC1) {
        uint8_t type = rx->n > 2u ? rx->buf[2] : 0u;
        uint16_t seq = rx->n >= 6u ? get_u16(rx->buf + 4) : 0u;
        fw_send_error(FW_E_TRUNCATED, type, seq, (uint16_t)rx->n);
    }
    rx_drop(rx, 1u);
}

void fw_rx_next(fw_rx_t *rx, fw_frame_t *f)
{
    for (;;) {
        uint16_t len;
        uint32_t total;
        uint32_t crc;
        if (!rx_fill(rx, 1u)) {
            rx_truncated(rx);
            continue;
        }
        if (rx->buf[0] != FW_MAGIC0) {
            rx_drop(rx, 1u);
            continue;
        }
        if (!rx_fill(rx, 2u)) {
            rx_truncated(rx);
            continue;
        }
        if (rx->buf[1] != FW_MAGIC1) {
            rx_drop(rx, 1u);
            continue;
        }
        if (!rx_fill(rx, FW_HEADER_SIZE)) {
            rx_truncated(rx);
            continue;
        }
        len = get_u16(rx->buf + 6);
        if (len > FW_PAYLOAD_MAX || (len & 3u) != 0u) {
            fw_send_error(FW_E_BAD_LENGTH, rx->buf[2], get_u16(rx->buf + 4), len);
            rx_drop(rx, 1u);
            continue;
        }
        total = FW_HEADER_SIZE + len + FW_CRC_SIZE;
        if (!rx_fill(rx, total)) {
            rx_truncated(rx);
            continue;
        }
        crc = fw_crc32_update(0xFFFFFFFFu, rx->buf, FW_HEADER_SIZE + len) ^ 0xFFFFFFFFu;
        if (crc != get_u32(rx->buf + FW_HEADER_SIZE + len)) {
            fw_send_error(FW_E_BAD_CRC, rx->buf[2], get_u16(rx->buf + 4), 0u);
            rx_drop(rx, 1u);
            continue;
        }
        f->type = rx->buf[2];
        f->seq = get_u16(rx->buf + 4);
        f->len = len;
        f->payload = rx->buf + FW_HEADER_SIZE;
        return;
    }
}

void fw_rx_consume(fw_rx_t *rx, const fw_frame_t *f)
{
    rx_drop(rx, FW_HEADER_SIZE + (uint32_t)f->len + FW_CRC_SIZE);
}

static void tx_raw(fw_tx_t *tx, const uint8_t *p, uint32_t n)
{
    uint32_t i;
    tx->crc = fw_crc32_update(tx->crc, p, n);
    for (i = 0u; i < n; ++i) {
        uart_putc(p[i]);
    }
}

void fw_tx_begin(fw_tx_t *tx, uint8_t type, uint16_t seq, uint16_t len)
{
    uint8_t h[FW_HEADER_SIZE];
    h[0] = FW_MAGIC0;
    h[1] = FW_MAGIC1;
    h[2] = type;
    h[3] = 0u;
    h[4] = (uint8_t)(seq & 0xFFu);
    h[5] = (uint8_t)(seq >> 8);
    h[6] = (uint8_t)(len & 0xFFu);
    h[7] = (uint8_t)(len >> 8);
    tx->crc = 0xFFFFFFFFu;
    tx->remaining = len;
    tx_raw(tx, h, FW_HEADER_SIZE);
}

void fw_tx_bytes(fw_tx_t *tx, const void *data, uint32_t n)
{
    if (n > tx->remaining) { /* never send more than announced */
        n = tx->remaining;
    }
    tx->remaining -= n;
    tx_raw(tx, (const uint8_t *)data, n);
}

void fw_tx_u32(fw_tx_t *tx, uint32_t v)
{
    uint8_t b[4];
    b[0] = (uint8_t)(v & 0xFFu);
    b[1] = (uint8_t)((v >> 8) & 0xFFu);
    b[2] = (uint8_t)((v >> 16) & 0xFFu);
    b[3] = (uint8_t)(v >> 24);
    fw_tx_bytes(tx, b, 4u);
}

void fw_tx_end(fw_tx_t *tx)
{
    uint32_t crc;
    uint32_t i;
    uint8_t b[4];
    static const uint8_t zero[4] = {0u, 0u, 0u, 0u};
    while (tx->remaining > 0u) { /* pad a short payload so the length stays true */
        fw_tx_bytes(tx, zero, tx->remaining < 4u ? tx->remaining : 4u);
    }
    crc = tx->crc ^ 0xFFFFFFFFu;
    b[0] = (uint8_t)(crc & 0xFFu);
    b[1] = (uint8_t)((crc >> 8) & 0xFFu);
    b[2] = (uint8_t)((crc >> 16) & 0xFFu);
    b[3] = (uint8_t)(crc >> 24);
    for (i = 0u; i < 4u; ++i) {
        uart_putc(b[i]);
    }
}

void fw_send_error(uint8_t code, uint8_t type, uint16_t seq, uint16_t detail)
{
    fw_tx_t tx;
    uint8_t p[4];
    p[0] = code;
    p[1] = type;
    p[2] = (uint8_t)(detail & 0xFFu);
    p[3] = (uint8_t)(detail >> 8);
    fw_tx_begin(&tx, FW_T_ERROR, seq, 4u);
    fw_tx_bytes(&tx, p, 4u);
    fw_tx_end(&tx);
}
