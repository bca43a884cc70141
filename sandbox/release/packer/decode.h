/* The payload the encoder writes (encode.c) and its decoder, shared by the Windows stub
 * (sandbox/release/packer/win32/stub.c) and the encoder's check mode: the arithmetic decoder
 * around model.h, then the x86 filter undone. The Linux stub (stub.S) is this decoder and
 * model.h written again in assembly, for size; tests/unit/test_stub_asm.py holds the two to
 * the same bytes. */
#ifndef PACKER_DECODE_H
#define PACKER_DECODE_H
#include "model.h"

/* The decoded size (the model's X86_TABLES, then the file), the machine code's range in it,
 * the check of the decoded bytes (cm_check), then the arithmetic-coded bits. */
typedef struct {
    uint32_t size, code_lo, code_hi, check;
    uint8_t bits[];
} Payload;

/* FNV-1a of `size` bytes: what a damaged stream would have to match by chance (2^-32). */
static uint32_t cm_check(const uint8_t *bytes, uint32_t size) {
    uint32_t h = 2166136261u;
    while (size--) h = (h ^ *bytes++) * 16777619u;
    return h;
}

/* `payload` decoded into `decoded` (payload->size bytes) by the zeroed `model`; 0, or 1 when
 * the payload is damaged: bits that run to `end` (the first byte it may not read: the coder
 * reads up to three bytes past the bits' end, of any value, so `end` is at least that far past
 * them), which also ends a size field too large long before `decoded` is full, or decoded
 * bytes whose check is not the payload's. A code range outside the size writes past
 * `decoded`: the stubs catch that fault (Linux) or the check fails. */
static int cm_decode(const Payload *payload, Model *model, uint8_t *decoded, const uint8_t *end) {
    model_init(model, decoded);
    model->code_lo = payload->code_lo, model->code_hi = payload->code_hi;
    const uint8_t *in = payload->bits;
    uint32_t x1 = 0, x2 = 0xffffffff, x = 0;
    for (int i = 0; i < 4; i++) x = x << 8 | *in++;
    for (uint32_t n = payload->size * 8; n; n--) {
        uint32_t mid = x1 + (uint32_t)(((uint64_t)(x2 - x1) * (uint32_t)model_predict(model)) >> 12);
        int y = x <= mid;
        if (y) x2 = mid; else x1 = mid + 1;
        model_update(model, y);
        while (!((x1 ^ x2) >> 24)) {
            if (in >= end) return 1;
            x1 <<= 8, x2 = x2 << 8 | 255, x = x << 8 | *in++;
        }
    }
    x86_filter(decoded, payload->code_lo, payload->code_hi, 1);
    return cm_check(decoded, payload->size) != payload->check;
}
#endif
