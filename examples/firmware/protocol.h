/* Binary frame protocol between the PIL host and the firmware.
 *
 * Frame (all multi-byte fields little-endian):
 *
 *   offset  size  field
 *   0       2     magic 0xA5 0x5A
 *   2       1     type
 *   3       1     flags (0; reserved)
 *   4       2     sequence number (reply echoes the request's)
 *   6       2     payload length in bytes (multiple of 4, <= FW_PAYLOAD_MAX)
 *   8       len   payload (32-bit words: IEEE-754 float32 or uint32)
 *   8+len   4     CRC-32 (IEEE 802.3 / zlib: reflected poly 0xEDB88320, init and final
 *                 xor 0xFFFFFFFF) over bytes 0 .. 8+len-1
 *
 * Resync: the receiver hunts for the magic.  A bad CRC or a bad length is answered ERROR,
 * and so is a frame left incomplete for FW_RX_TIMEOUT_TICKS SysTick ticks (line idle:
 * ERROR/TRUNCATED, detail = bytes buffered).  In every case the receiver then drops the
 * damaged frame's first byte and rescans the buffered bytes, so a good frame sent right
 * behind a damaged one is still found.  Only a complete frame with a good CRC and the
 * exact length for its type reaches the controller. */
#ifndef FW_PROTOCOL_H
#define FW_PROTOCOL_H

#include <stdint.h>

#define FW_PROTOCOL_VERSION 3u

#define FW_MAGIC0 0xA5u
#define FW_MAGIC1 0x5Au
#define FW_HEADER_SIZE 8u
#define FW_CRC_SIZE 4u

/* request types (host -> firmware); the reply type is request | 0x80 */
#define FW_T_INFO 0x01u      /* -> u32 words, see main.c */
#define FW_T_CONFIG 0x02u    /* STATE, Q0, PARAMS, GAINS, OPTIONS, PROFILE, ACTUATORS,
                                TRAJECTORY -> empty (main.c handle_config) */
#define FW_T_STEP 0x03u      /* T, Q, QD -> u32 ticks, TAU, LOG */
#define FW_T_GET_STATE 0x04u /* -> STATE */
#define FW_T_CALIBRATE 0x05u /* u32 n -> u32 ticks of a 2n-instruction loop */
#define FW_T_REPLY 0x80u
#define FW_T_ERROR 0xFFu     /* u8 code, u8 offending type, u16 detail */

/* error codes */
#define FW_E_BAD_CRC 1u
#define FW_E_BAD_LENGTH 2u     /* detail: expected length (or the bad one if over max) */
#define FW_E_UNKNOWN_TYPE 3u
#define FW_E_TRUNCATED 4u      /* detail: bytes received */
#define FW_E_NOT_CONFIGURED 5u
#define FW_E_STEP_FAILED 6u    /* detail: return value of the controller step */
#define FW_E_FAULT 7u          /* detail: exception number (IPSR); firmware halted */

#ifndef FW_PAYLOAD_MAX
#define FW_PAYLOAD_MAX 1024u
#endif
#define FW_FRAME_MAX (FW_HEADER_SIZE + FW_PAYLOAD_MAX + FW_CRC_SIZE)

/* Inter-byte receive timeout in SysTick ticks (40 ns each on mps2): 10 ms of virtual time,
 * about 0.3-0.4 s of wall time in QEMU (the MMIO polling loop runs ~25-30 M instr/s). */
#ifndef FW_RX_TIMEOUT_TICKS
#define FW_RX_TIMEOUT_TICKS 250000u
#endif

typedef struct {
    uint8_t buf[FW_FRAME_MAX];
    uint32_t n; /* valid bytes at buf[0..n) */
} fw_rx_t;

typedef struct {
    uint8_t type;
    uint16_t seq;
    uint16_t len;
    const uint8_t *payload; /* points into the rx buffer until fw_rx_consume() */
} fw_frame_t;

uint32_t fw_crc32_update(uint32_t crc, const uint8_t *data, uint32_t n);

void fw_rx_init(fw_rx_t *rx);
/* Blocks until a complete, CRC-checked frame is at the head of the buffer (returns it in
 * *f); protocol errors on the way are answered with ERROR frames here. */
void fw_rx_next(fw_rx_t *rx, fw_frame_t *f);
/* Drop the frame returned by fw_rx_next(). */
void fw_rx_consume(fw_rx_t *rx, const fw_frame_t *f);

/* Streaming transmit: header, payload pieces, CRC. */
typedef struct {
    uint32_t crc;
    uint32_t remaining;
} fw_tx_t;

void fw_tx_begin(fw_tx_t *tx, uint8_t type, uint16_t seq, uint16_t len);
void fw_tx_bytes(fw_tx_t *tx, const void *data, uint32_t n);
void fw_tx_u32(fw_tx_t *tx, uint32_t v);
void fw_tx_end(fw_tx_t *tx);

void fw_send_error(uint8_t code, uint8_t type, uint16_t seq, uint16_t detail);

#endif
