/* PIL firmware main loop: receive a frame, dispatch, reply.
 *
 * The controller (msrm_control.c/.h, CasADi-generated, casadi_real = float) is used only
 * through its header: the typed entry point msrm_control_step_call (structs of named port
 * pointers), MSRM_CONTROL_STEP_SZ_{IW,W}, and for every input and output
 * MSRM_CONTROL_STEP_{IN,OUT}_<NAME>_SIZE.
 *
 * All controller data (state, set point, parameters, gains, options, profile, actuator limits,
 * trajectory, work buffers, receive buffer) lives in main()'s frame and is passed by pointer: no mutable globals in the
 * controller path.  A frame changes controller data only when it is complete, has a good
 * CRC and exactly the length of its type; a failed step leaves the state unchanged. */
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "msrm_control.h"
#include "protocol.h"
#include "systick.h"
#include "uart.h"

#define FW_BAUD 115200u

#define N_T MSRM_CONTROL_STEP_IN_T_SIZE
#define N_Q MSRM_CONTROL_STEP_IN_Q_SIZE
#define N_QD MSRM_CONTROL_STEP_IN_QD_SIZE
#define N_STATE MSRM_CONTROL_STEP_IN_STATE_SIZE
#define N_Q0 MSRM_CONTROL_STEP_IN_Q0_SIZE
#define N_PARAMS MSRM_CONTROL_STEP_IN_PARAMS_SIZE
#define N_GAINS MSRM_CONTROL_STEP_IN_GAINS_SIZE
#define N_OPTIONS MSRM_CONTROL_STEP_IN_OPTIONS_SIZE
#define N_PROFILE MSRM_CONTROL_STEP_IN_PROFILE_SIZE
#define N_ACTUATORS MSRM_CONTROL_STEP_IN_ACTUATORS_SIZE
#define N_TRAJECTORY MSRM_CONTROL_STEP_IN_TRAJECTORY_SIZE
#define N_TAU MSRM_CONTROL_STEP_OUT_TAU_SIZE
#define N_STATE_NEXT MSRM_CONTROL_STEP_OUT_STATE_NEXT_SIZE
#define N_LOG MSRM_CONTROL_STEP_OUT_LOG_SIZE

#define CONFIG_WORDS \
    (N_STATE + N_Q0 + N_PARAMS + N_GAINS + N_OPTIONS + N_PROFILE + N_ACTUATORS + N_TRAJECTORY)
#define STEP_WORDS (N_T + N_Q + N_QD)
#define STEP_REPLY_WORDS (1 + N_TAU + N_LOG)
#define INFO_WORDS 25

#if 4 * CONFIG_WORDS > FW_PAYLOAD_MAX || 4 * STEP_REPLY_WORDS > FW_PAYLOAD_MAX || \
    4 * N_STATE > FW_PAYLOAD_MAX
#error "controller interface too large for FW_PAYLOAD_MAX: build with -DFW_PAYLOAD_MAX=<bytes>"
#endif

/* zero-sized interfaces must still give valid C arrays */
#define FW_DIM(n) ((n) > 0 ? (n) : 1)
#define FW_STATIC_ASSERT(name, cond) typedef char fw_assert_##name[(cond) ? 1 : -1]

FW_STATIC_ASSERT(real_is_float32, sizeof(casadi_real) == 4);
FW_STATIC_ASSERT(state_next_matches_state, N_STATE_NEXT == N_STATE);
FW_STATIC_ASSERT(float_is_float32, sizeof(float) == 4);

typedef struct {
    casadi_real state[FW_DIM(N_STATE)];
    casadi_real q0[FW_DIM(N_Q0)];
    casadi_real params[FW_DIM(N_PARAMS)];
    casadi_real gains[FW_DIM(N_GAINS)];
    casadi_real options[FW_DIM(N_OPTIONS)];
    casadi_real profile[FW_DIM(N_PROFILE)];
    casadi_real actuators[FW_DIM(N_ACTUATORS)];
    casadi_real trajectory[FW_DIM(N_TRAJECTORY)];
    uint32_t configured;
} fw_controller_t;

typedef struct {
    casadi_real t[FW_DIM(N_T)];
    casadi_real q[FW_DIM(N_Q)];
    casadi_real qd[FW_DIM(N_QD)];
    casadi_real tau[FW_DIM(N_TAU)];
    casadi_real state_next[FW_DIM(N_STATE_NEXT)];
    casadi_real log[FW_DIM(N_LOG)];
    casadi_int iw[FW_DIM(MSRM_CONTROL_STEP_SZ_IW)];
    casadi_real w[FW_DIM(MSRM_CONTROL_STEP_SZ_W)];
} fw_step_io_t;

uint32_t fw_stack_used(void); /* startup.c */
uint32_t fw_stack_size(void); /* startup.c */
void fw_fault(uint32_t exception);

/* copy n float32 words out of a payload (little-endian target: byte copy is exact) */
static const uint8_t *take(casadi_real *dst, const uint8_t *p, uint32_t n)
{
    memcpy(dst, p, 4u * n);
    return p + 4u * n;
}

static int check_len(const fw_frame_t *f, uint32_t expected)
{
    if (f->len != expected) {
        fw_send_error(FW_E_BAD_LENGTH, f->type, f->seq, (uint16_t)expected);
        return 0;
    }
    return 1;
}

static void reply_empty(const fw_frame_t *f)
{
    fw_tx_t tx;
    fw_tx_begin(&tx, (uint8_t)(f->type | FW_T_REPLY), f->seq, 0u);
    fw_tx_end(&tx);
}

static void handle_info(const fw_controller_t *c, const fw_frame_t *f)
{
    static const uint32_t sizes[18] = {
        N_T, N_Q, N_QD, N_STATE, N_Q0, N_PARAMS, N_GAINS, N_OPTIONS, N_PROFILE, N_ACTUATORS,
        N_TRAJECTORY,
        N_TAU, N_STATE_NEXT, N_LOG,
        MSRM_CONTROL_STEP_SZ_ARG, MSRM_CONTROL_STEP_SZ_RES,
        MSRM_CONTROL_STEP_SZ_IW, MSRM_CONTROL_STEP_SZ_W,
    };
    fw_tx_t tx;
    uint32_t i;
    if (!check_len(f, 0u)) {
        return;
    }
    fw_tx_begin(&tx, FW_T_INFO | FW_T_REPLY, f->seq, 4u * INFO_WORDS);
    fw_tx_u32(&tx, FW_PROTOCOL_VERSION);
    for (i = 0u; i < 18u; ++i) {
        fw_tx_u32(&tx, sizes[i]);
    }
    fw_tx_u32(&tx, fw_stack_size());
    fw_tx_u32(&tx, fw_stack_used());
    fw_tx_u32(&tx, FW_SYSCLK_HZ);
    fw_tx_u32(&tx, c->configured);
    fw_tx_u32(&tx, FW_RX_TIMEOUT_TICKS);
    fw_tx_u32(&tx, FW_PAYLOAD_MAX);
    fw_tx_end(&tx);
}

static void handle_config(fw_controller_t *c, const fw_frame_t *f)
{
    const uint8_t *p = f->payload;
    if (!check_len(f, 4u * CONFIG_WORDS)) {
        return;
    }
    p = take(c->state, p, N_STATE);
    p = take(c->q0, p, N_Q0);
    p = take(c->params, p, N_PARAMS);
    p = take(c->gains, p, N_GAINS);
    p = take(c->options, p, N_OPTIONS);
    p = take(c->profile, p, N_PROFILE);
    p = take(c->actuators, p, N_ACTUATORS);
    (void)take(c->trajectory, p, N_TRAJECTORY);
    c->configured = 1u;
    reply_empty(f);
}

static void handle_step(fw_controller_t *c, fw_step_io_t *io, const fw_frame_t *f)
{
    const uint8_t *p = f->payload;
    uint64_t t0;
    uint64_t t1;
    int ret;
    fw_tx_t tx;
    msrm_control_step_in in;
    msrm_control_step_out out;
    if (!check_len(f, 4u * STEP_WORDS)) {
        return;
    }
    if (!c->configured) {
        fw_send_error(FW_E_NOT_CONFIGURED, f->type, f->seq, 0u);
        return;
    }
    p = take(io->t, p, N_T);
    p = take(io->q, p, N_Q);
    (void)take(io->qd, p, N_QD);

    /* the typed entry point of the header: named ports instead of arg[]/res[] */
    in.t = io->t;
    in.q = io->q;
    in.qd = io->qd;
    in.state = c->state;
    in.q0 = c->q0;
    in.params = c->params;
    in.gains = c->gains;
    in.options = c->options;
    in.profile = c->profile;
    in.trajectory = c->trajectory;
#ifdef MSRM_CONTROL_STEP_IN_TAU_MEAS
    /* No load sensor on the target: a NULL input reads as zeros (header block). */
    in.tau_meas = 0;
#endif
    /* Actuator limits of the tension allocation, from CONFIG. */
    in.actuators = c->actuators;
    out.tau = io->tau;
    out.state_next = io->state_next; /* separate: a failed step leaves the state unchanged */
    out.log = io->log;
#ifdef MSRM_CONTROL_STEP_OUT_TENSION
    /* The cable tensions and chamber pressures are also entries of the log (MSRM_LOG_TENSION,
     * MSRM_LOG_PRESSURE), which the STEP reply carries; a NULL output is skipped. */
    out.tension = 0;
    out.pressure = 0;
#endif

    t0 = systick_now();
    ret = msrm_control_step_call(&in, &out, io->iw, io->w);
    t1 = systick_now();

    if (ret != 0) {
        fw_send_error(FW_E_STEP_FAILED, f->type, f->seq, (uint16_t)ret);
        return;
    }
    memcpy(c->state, io->state_next, sizeof(casadi_real) * N_STATE);

    fw_tx_begin(&tx, FW_T_STEP | FW_T_REPLY, f->seq, 4u * STEP_REPLY_WORDS);
    fw_tx_u32(&tx, (uint32_t)(t1 - t0));
    fw_tx_bytes(&tx, io->tau, 4u * N_TAU);
    fw_tx_bytes(&tx, io->log, 4u * N_LOG);
    fw_tx_end(&tx);
}

static void handle_get_state(const fw_controller_t *c, const fw_frame_t *f)
{
    fw_tx_t tx;
    if (!check_len(f, 0u)) {
        return;
    }
    fw_tx_begin(&tx, FW_T_GET_STATE | FW_T_REPLY, f->seq, 4u * N_STATE);
    fw_tx_bytes(&tx, c->state, 4u * N_STATE);
    fw_tx_end(&tx);
}

static void handle_calibrate(const fw_frame_t *f)
{
    fw_tx_t tx;
    uint32_t n;
    uint32_t ticks;
    if (!check_len(f, 4u)) {
        return;
    }
    n = (uint32_t)f->payload[0] | ((uint32_t)f->payload[1] << 8) |
        ((uint32_t)f->payload[2] << 16) | ((uint32_t)f->payload[3] << 24);
    ticks = systick_calibrate(n);
    fw_tx_begin(&tx, FW_T_CALIBRATE | FW_T_REPLY, f->seq, 4u);
    fw_tx_u32(&tx, ticks);
    fw_tx_end(&tx);
}

void fw_fault(uint32_t exception)
{
    fw_send_error(FW_E_FAULT, 0u, 0xFFFFu, (uint16_t)exception);
    for (;;) {
    }
}

int main(void)
{
    fw_controller_t ctrl;
    fw_step_io_t io;
    fw_rx_t rx;
    fw_frame_t f;

    memset(&ctrl, 0, sizeof ctrl);
    memset(&io, 0, sizeof io);
    systick_init();
    uart_init(FW_BAUD);
    fw_rx_init(&rx);

    for (;;) {
        fw_rx_next(&rx, &f);
        switch (f.type) {
        case FW_T_INFO:
            handle_info(&ctrl, &f);
            break;
        case FW_T_CONFIG:
            handle_config(&ctrl, &f);
            break;
        case FW_T_STEP:
            handle_step(&ctrl, &io, &f);
            break;
        case FW_T_GET_STATE:
            handle_get_state(&ctrl, &f);
            break;
        case FW_T_CALIBRATE:
            handle_calibrate(&f);
            break;
        default:
            fw_send_error(FW_E_UNKNOWN_TYPE, f.type, f.seq, 0u);
            break;
        }
        fw_rx_consume(&rx, &f);
    }
}
