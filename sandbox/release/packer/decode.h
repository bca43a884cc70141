/* The payload the encoder writes (encode.c) and its decoder, shared by both stubs (stub.c
 * here for Linux, sandbox/release/packer/win32/stub.c for Windows) and the encoder's check
 * mode: the arithmetic decoder around model.h, then the x86 filter undone. */
#ifndef PACKER_DECODE_H
#define PACKER_DECODE_H
#include "model.h"

/* The decoded size (the model's X86_TABLES, then the file), the machine code's range in it,
 * then the arithmetic-coded bits. */
typedef struct {
    uint32_t size, code_lo, code_hi;
    uint8_t bits[];
} Payload;

/* `payload` decoded into `decoded` (payload->size bytes) by the zeroed `model`. The coder
 * reads up to three bytes past the bits' end (any values: the last byte settles it). */
static void cm_decode(const Payload *payload, Model *model, uint8_t *decoded) {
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
        while (!((x1 ^ x2) >> 24)) x1 <<= 8, x2 = x2 << 8 | 255, x = x << 8 | *in++;
    }
    x86_filter(decoded, payload->code_lo, payload->code_hi, 1);
}
#endif
